# Snapshots (CLI and HTTP): the result decoder and the request decoder over the renderer.
add_library(funnelras_snapshot
  snapshot.cpp
)
add_library(funnelras::snapshot ALIAS funnelras_snapshot)
target_include_directories(funnelras_snapshot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(funnelras_snapshot PUBLIC cxx_std_20)
target_link_libraries(funnelras_snapshot PUBLIC funnelras::codec funnelras::render
                      PRIVATE funnelras_warnings)
target_compile_definitions(funnelras_snapshot PUBLIC FUNNELRAS_HAVE_RENDER)
