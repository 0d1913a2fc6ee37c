# Google Benchmark for the engine: `build/bench/engine_bench` (see README for the figures).
add_executable(engine_bench engine_bench.cpp ${PROJECT_SOURCE_DIR}/tests/test_util.cpp)
target_include_directories(engine_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(engine_bench PRIVATE funnelras::engine benchmark::benchmark
                      funnelras_warnings)

# Strategies compared on seeded arena families: `build/bench/strategy_report [ARENAS_PER_FAMILY]`.
add_executable(strategy_report strategy_report.cpp ${PROJECT_SOURCE_DIR}/tests/test_util.cpp)
target_include_directories(strategy_report PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(strategy_report PRIVATE funnelras::engine funnelras_warnings)

# Renderer: a 1024 × 768 snapshot of paper-fig per GL backend, `build/bench/render_bench`.
if(TARGET funnelras_render)
  add_executable(render_bench render_bench.cpp ${PROJECT_SOURCE_DIR}/tests/test_util.cpp)
  target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(render_bench PRIVATE funnelras::render benchmark::benchmark
                        funnelras_warnings)
endif()
