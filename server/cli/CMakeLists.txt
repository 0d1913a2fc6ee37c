# The command-line tool: funnelras synthesize | serve | snapshot | export | map | merge |
# robustness, one CLI11 parser (app.cpp)
# and a file per subcommand. The subcommands are a library so the tests can run them in
# process; main.cpp only calls Main().
#
# Two programs: `funnelras` (funnelras_cli_core) links no HTTP library, and its `serve` becomes
# `funnelras-serve` (serve_program.h), which runs the server in process (serve_run.cpp). The
# tests link funnelras::cli, both.
find_package(CLI11 REQUIRED)
add_library(funnelras_cli_core STATIC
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
  serve_program.cpp
  shard.cpp
  snapshot_command.cpp
  synthesize_command.cpp
  validators.cpp
)
target_link_libraries(funnelras_cli_core PUBLIC funnelras::codec funnelras::export funnelras::sweep
                      funnelras::http_headers CLI11::CLI11
                      PRIVATE funnelras::version funnelras_warnings)
funnelras_precompile(funnelras_cli_core <nlohmann/json.hpp> <Eigen/Dense> <vector> <string>)
if(TARGET funnelras_snapshot)
  target_link_libraries(funnelras_cli_core PUBLIC funnelras::snapshot)
endif()

add_library(funnelras_cli STATIC serve_run.cpp)
add_library(funnelras::cli ALIAS funnelras_cli)
target_link_libraries(funnelras_cli PUBLIC funnelras_cli_core funnelras::http
                      PRIVATE funnelras_warnings)

add_executable(funnelras main.cpp)
target_link_libraries(funnelras PRIVATE funnelras_cli_core funnelras_warnings)
add_executable(funnelras-serve serve_main.cpp)
target_link_libraries(funnelras-serve PRIVATE funnelras::cli funnelras_warnings)
# `funnelras serve` runs the server program from its own directory.
add_dependencies(funnelras funnelras-serve)
# Where the README, scripts/run.sh, the Dockerfile and bench/ run them from.
set_target_properties(funnelras funnelras-serve PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/server)
