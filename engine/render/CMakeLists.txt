# Off-screen renderer: the only target that uses GL. Two context backends, chosen at run time:
# OSMesa (libosmesa6-dev; gone from Mesa >= 25.1) and EGL on Mesa's surfaceless platform
# (libegl-dev). Either may be missing at build time, not both. Neither library is linked: the
# backend opens it with dlopen on first use (gl_library.h), so a program that draws nothing
# never loads Mesa, LLVM and the rest; their headers give only the types. GL entry points come
# from the backend (OSMesaGetProcAddress, eglGetProcAddress), so libGL is never linked either.
add_library(funnelras_render
  src/font.cpp
  src/ticks.cpp
  src/camera.cpp
  src/pen.cpp
  src/world.cpp
  src/map_layer.cpp
  src/axes.cpp
  src/legend.cpp
  src/scene.cpp
  src/options.cpp
  src/png.cpp
  src/gl_functions.cpp
  src/gl_library.cpp
  src/gl_osmesa.cpp
  src/gl_egl.cpp
  src/renderer.cpp
)
add_library(funnelras::render ALIAS funnelras_render)
# Text: FreeType (libfreetype-dev) and DejaVu Sans (fonts-dejavu-core), read at run time from
# FUNNELRAS_DEFAULT_FONT unless $FUNNELRAS_FONT names another file.
pkg_check_modules(FUNNELRAS_FREETYPE REQUIRED IMPORTED_TARGET GLOBAL freetype2)
set(FUNNELRAS_DEFAULT_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH
    "The TrueType font snapshots write with (fonts-dejavu-core); $FUNNELRAS_FONT overrides it")
target_compile_definitions(funnelras_render PRIVATE
                           FUNNELRAS_DEFAULT_FONT="${FUNNELRAS_DEFAULT_FONT}")
target_include_directories(funnelras_render
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(funnelras_render SYSTEM PRIVATE ${FUNNELRAS_GLCOREARB_DIR})
target_compile_features(funnelras_render PUBLIC cxx_std_20)
target_link_libraries(funnelras_render PUBLIC funnelras::engine
                      PRIVATE PNG::PNG PkgConfig::FUNNELRAS_FREETYPE ${CMAKE_DL_LIBS}
                              funnelras_warnings)
foreach(backend OSMESA EGL)
  if(FUNNELRAS_${backend}_FOUND)
    target_include_directories(funnelras_render SYSTEM PRIVATE
                               ${FUNNELRAS_${backend}_INCLUDE_DIRS})
    target_compile_options(funnelras_render PRIVATE ${FUNNELRAS_${backend}_CFLAGS_OTHER})
    target_compile_definitions(funnelras_render PRIVATE FUNNELRAS_RENDER_HAVE_${backend})
  endif()
endforeach()
set_target_properties(funnelras_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
funnelras_precompile(funnelras_render <Eigen/Dense> <vector> <string> <optional>)
