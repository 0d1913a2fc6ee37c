# Export: one run's controller as a dependency-free C99 header (funnelras export, POST
# /api/v1/export). Reads result documents with nlohmann_json, like the codec.
add_library(funnelras_export
  export_c.cpp
  export_run.cpp
)
add_library(funnelras::export ALIAS funnelras_export)
target_include_directories(funnelras_export PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(funnelras_export PUBLIC cxx_std_20)
target_link_libraries(funnelras_export PUBLIC funnelras::engine nlohmann_json::nlohmann_json
                      PRIVATE funnelras::version funnelras_warnings)
