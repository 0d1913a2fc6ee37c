# The server side, one folder per library:
#   codec/     JSON <-> engine values (the only place the engine's values meet nlohmann_json)
#   snapshot/  the snapshot request and result decoding over the renderer (when it is built)
#   http/      the HTTP server (cpp-httplib): routes, OpenAPI document, problem+json errors
#   cli/       the funnelras executable: synthesize | serve | snapshot
# Each library's public headers are in its include/; everything else is private to it.
add_subdirectory(codec)
if(TARGET funnelras_render)
  add_subdirectory(snapshot)
endif()
add_subdirectory(http)
add_subdirectory(cli)
