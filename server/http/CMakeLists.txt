# HTTP server (cpp-httplib): routes, OpenAPI document, problem+json errors, static web/.
# One concept a file; the headers beside the sources are private to this library.
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto: SHA-256 for the page's CSP hash
find_package(ZLIB REQUIRED)  # a streamed answer's lines, gzipped one by one
# Debian ships cpp-httplib split: httplib.h declares, libcpp-httplib.so implements, and the
# library was built with OpenSSL, zlib and Brotli on. Its pkg-config file carries the matching
# -D flags; without them httplib::Request has a different layout than the library's (ODR).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
add_library(funnelras_http
  api_handlers.cpp
  connection_pool.cpp
  cpu_slots.cpp
  error_answers.cpp
  example_store.cpp
  export_route.cpp
  http_server.cpp
  job_routes.cpp
  jobs.cpp
  httplib_workarounds.cpp
  iterations_route.cpp
  json_body.cpp
  map_route.cpp
  openapi.cpp
  printable.cpp
  problem_details.cpp
  request_guard.cpp
  request_limits.cpp
  request_log.cpp
  robustness_route.cpp
  route_table.cpp
  sessions.cpp
  snapshot_route.cpp
  static_files.cpp
  synthesis_stream.cpp
  synthesize_query.cpp
)
add_library(funnelras::http ALIAS funnelras_http)
# The public header alone (ServerOptions for the command line's flags), without the libraries:
# `funnelras` parses `serve`'s flags and links none of them (server/cli).
add_library(funnelras_http_headers INTERFACE)
add_library(funnelras::http_headers ALIAS funnelras_http_headers)
target_include_directories(funnelras_http_headers INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(funnelras_http_headers INTERFACE FUNNELRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# In a unity batch GCC 12 inlines the slot's destructor into jobs.cpp and reports its pointer as
# maybe uninitialized inside std::optional (a false positive; the pointer is set by every
# constructor): the file is compiled on its own.
set_source_files_properties(cpu_slots.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(funnelras_http SYSTEM PUBLIC ${HTTPLIB_INCLUDE_DIR})
target_link_libraries(funnelras_http PUBLIC funnelras::http_headers funnelras::codec funnelras::export funnelras::sweep Threads::Threads
                      PRIVATE funnelras::version funnelras_warnings OpenSSL::Crypto ZLIB::ZLIB)
target_link_libraries(funnelras_http PUBLIC PkgConfig::CPP_HTTPLIB)
funnelras_precompile(funnelras_http <Eigen/Dense> <nlohmann/json.hpp> <httplib.h> <vector> <string>)
if(TARGET funnelras_snapshot)
  target_link_libraries(funnelras_http PUBLIC funnelras::snapshot)
endif()
