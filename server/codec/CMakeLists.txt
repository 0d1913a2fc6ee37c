# Codec: JSON <-> engine values. The only place the engine's values meet nlohmann_json.
add_library(funnelras_codec
  decoder.cpp
  encode.cpp
  errors.cpp
  json_text.cpp
  json_writer.cpp
  models.cpp
  params.cpp
  result_decode.cpp
  result_encode.cpp
  result_parts.cpp
  result_stream.cpp
  result_write.cpp
  scenario_decode.cpp
  scenario_encode.cpp
)
add_library(funnelras::codec ALIAS funnelras_codec)
target_include_directories(funnelras_codec PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(funnelras_codec PUBLIC cxx_std_20)
target_link_libraries(funnelras_codec PUBLIC funnelras::engine nlohmann_json::nlohmann_json
                      PRIVATE funnelras_warnings)
funnelras_precompile(funnelras_codec <nlohmann/json.hpp> <Eigen/Dense> <vector> <string>)
