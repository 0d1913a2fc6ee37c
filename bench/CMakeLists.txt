# Google Benchmark for the engine: `build/bench/engine_bench` (see README for the figures).
add_executable(engine_bench engine_bench.cpp ${PROJECT_SOURCE_DIR}/tests/test_util.cpp)
target_include_directories(engine_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(engine_bench PRIVATE funnelras::engine benchmark::benchmark
                      funnelras_warnings)
