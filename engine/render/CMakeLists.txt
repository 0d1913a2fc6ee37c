# Off-screen renderer: the only target that links GL. Two context backends, chosen at run time:
# OSMesa (libosmesa6-dev; gone from Mesa >= 25.1) and EGL on Mesa's surfaceless platform
# (libegl-dev). Either may be missing at build time, not both. GL entry points are loaded from
# the backend (OSMesaGetProcAddress, eglGetProcAddress), so libGL itself is never linked.
add_library(funnelras_render
  src/font.cpp
  src/ticks.cpp
  src/camera.cpp
  src/pen.cpp
  src/world.cpp
  src/axes.cpp
  src/legend.cpp
  src/scene.cpp
  src/options.cpp
  src/png.cpp
  src/gl_functions.cpp
  src/gl_osmesa.cpp
  src/gl_egl.cpp
  src/renderer.cpp
)
add_library(funnelras::render ALIAS funnelras_render)
target_include_directories(funnelras_render
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(funnelras_render SYSTEM PRIVATE ${FUNNELRAS_GLCOREARB_DIR})
target_compile_features(funnelras_render PUBLIC cxx_std_20)
target_link_libraries(funnelras_render PUBLIC funnelras::engine PRIVATE PNG::PNG funnelras_warnings)
if(FUNNELRAS_OSMESA_FOUND)
  target_link_libraries(funnelras_render PRIVATE PkgConfig::FUNNELRAS_OSMESA)
  target_compile_definitions(funnelras_render PRIVATE FUNNELRAS_RENDER_HAVE_OSMESA)
endif()
if(FUNNELRAS_EGL_FOUND)
  target_link_libraries(funnelras_render PRIVATE PkgConfig::FUNNELRAS_EGL)
  target_compile_definitions(funnelras_render PRIVATE FUNNELRAS_RENDER_HAVE_EGL)
endif()
set_target_properties(funnelras_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
