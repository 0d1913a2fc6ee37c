# The command-line tool: funnelras synthesize | serve | snapshot | export | map | merge |
# robustness, one CLI11 parser (app.cpp)
# and a file per subcommand. The subcommands are a library so the tests can run them in
# process; main.cpp only calls Main().
find_package(CLI11 REQUIRED)
add_library(funnelras_cli STATIC
  app.cpp
  export_command.cpp
  input.cpp
  interrupt.cpp
  map_command.cpp
  merge_command.cpp
  output.cpp
  progress.cpp
  robustness_command.cpp
  run_summary.cpp
  serve_command.cpp
  shard.cpp
  snapshot_command.cpp
  synthesize_command.cpp
  validators.cpp
)
add_library(funnelras::cli ALIAS funnelras_cli)
target_link_libraries(funnelras_cli PUBLIC funnelras::codec funnelras::export funnelras::sweep funnelras::http CLI11::CLI11
                      PRIVATE funnelras::version funnelras_warnings)
funnelras_precompile(funnelras_cli <nlohmann/json.hpp> <Eigen/Dense> <vector> <string>)
if(TARGET funnelras_snapshot)
  target_link_libraries(funnelras_cli PUBLIC funnelras::snapshot)
endif()

add_executable(funnelras main.cpp)
target_link_libraries(funnelras PRIVATE funnelras::cli funnelras_warnings)
# Where the README, scripts/run.sh, the Dockerfile and bench/ run it from.
set_target_properties(funnelras PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/server)
