# Codec: JSON <-> engine values. The only place the engine's values meet nlohmann_json.
add_library(funnelras_codec
  src/codec.cpp
)
add_library(funnelras::codec ALIAS funnelras_codec)
target_include_directories(funnelras_codec PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(funnelras_codec PUBLIC cxx_std_20)
target_link_libraries(funnelras_codec PUBLIC funnelras::engine nlohmann_json::nlohmann_json
                      PRIVATE funnelras_warnings)

# The command-line tool: funnelras synthesize | serve | snapshot.
add_executable(funnelras
  src/main.cpp
  src/cli.cpp
)
target_include_directories(funnelras PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(funnelras PRIVATE funnelras::codec funnelras_warnings)

# Snapshots (CLI and HTTP): the result decoder and the request decoder over the renderer.
if(TARGET funnelras_render)
  add_library(funnelras_snapshot
    src/snapshot.cpp
  )
  add_library(funnelras::snapshot ALIAS funnelras_snapshot)
  target_include_directories(funnelras_snapshot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
  target_compile_features(funnelras_snapshot PUBLIC cxx_std_20)
  target_link_libraries(funnelras_snapshot PUBLIC funnelras::codec funnelras::render
                        PRIVATE funnelras_warnings)
  target_compile_definitions(funnelras_snapshot PUBLIC FUNNELRAS_HAVE_RENDER)
  target_link_libraries(funnelras PRIVATE funnelras::snapshot)
endif()

# HTTP server (cpp-httplib): routes, OpenAPI document, problem+json errors, static web/.
find_package(Threads REQUIRED)
# Debian ships cpp-httplib split: httplib.h declares, libcpp-httplib.so implements, and the
# library was built with OpenSSL, zlib and Brotli on. Its pkg-config file carries the matching
# -D flags; without them httplib::Request has a different layout than the library's (ODR).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
add_library(funnelras_http
  src/http_server.cpp
  src/openapi.cpp
  src/serve_command.cpp
)
add_library(funnelras::http ALIAS funnelras_http)
target_include_directories(funnelras_http PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(funnelras_http SYSTEM PUBLIC ${HTTPLIB_INCLUDE_DIR})
target_link_libraries(funnelras_http PUBLIC funnelras::codec Threads::Threads PRIVATE funnelras_warnings)
target_link_libraries(funnelras_http PUBLIC PkgConfig::CPP_HTTPLIB)
target_compile_definitions(funnelras_http PUBLIC
  FUNNELRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PRIVATE FUNNELRAS_VERSION="${PROJECT_VERSION}")
if(TARGET funnelras_snapshot)
  target_link_libraries(funnelras_http PUBLIC funnelras::snapshot)
endif()
target_link_libraries(funnelras PRIVATE funnelras::http)
