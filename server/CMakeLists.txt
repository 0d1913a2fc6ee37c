# The server side, one folder per library:
#   codec/     JSON <-> engine values (the only place the engine's values meet nlohmann_json)
#   export/    one run's controller as a dependency-free C99 header
#   sweep/     the where-it-works map over a grid of starts, and its format
#   snapshot/  the snapshot request and result decoding over the renderer (when it is built)
#   http/      the HTTP server (cpp-httplib): routes, OpenAPI document, problem+json errors
#   cli/       the funnelras executable: synthesize | serve | snapshot | export
# Each library's public headers are in its include/; everything else is private to it.

# funnelras/version.h, generated from project(VERSION): the one version string of the front
# doors (health, OpenAPI, --version).
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/funnelras/version.h @ONLY)
add_library(funnelras_version INTERFACE)
add_library(funnelras::version ALIAS funnelras_version)
target_include_directories(funnelras_version INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)

add_subdirectory(codec)
add_subdirectory(export)
add_subdirectory(sweep)
if(TARGET funnelras_render)
  add_subdirectory(snapshot)
endif()
add_subdirectory(http)
add_subdirectory(cli)
