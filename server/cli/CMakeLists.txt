# The command-line tool: funnelras synthesize | serve | snapshot. The subcommands are a
# library so the tests can run them in process; main.cpp only dispatches.
add_library(funnelras_cli STATIC
  cli.cpp
  serve_command.cpp
)
add_library(funnelras::cli ALIAS funnelras_cli)
target_link_libraries(funnelras_cli PUBLIC funnelras::codec funnelras::http
                      PRIVATE funnelras::version funnelras_warnings)
if(TARGET funnelras_snapshot)
  target_link_libraries(funnelras_cli PUBLIC funnelras::snapshot)
endif()

add_executable(funnelras main.cpp)
target_link_libraries(funnelras PRIVATE funnelras::cli funnelras::version funnelras_warnings)
