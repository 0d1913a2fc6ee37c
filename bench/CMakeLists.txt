# Google Benchmark for the engine: `build/bench/engine_bench` (see README for the figures).
add_executable(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE funnelras_test_support benchmark::benchmark
                      funnelras_warnings)

# The codec: ParseJson on 1 MiB hostile bodies and the encoding of paper-fig's result,
# `build/bench/codec_bench`.
if(TARGET funnelras_codec)
  add_executable(codec_bench codec_bench.cpp)
  target_link_libraries(codec_bench PRIVATE funnelras::codec benchmark::benchmark
                        funnelras_warnings)
  target_compile_definitions(codec_bench PRIVATE
    FUNNELRAS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
endif()

# Strategies compared on seeded arena families: `build/bench/strategy_report [ARENAS_PER_FAMILY]`.
add_executable(strategy_report strategy_report.cpp)
target_link_libraries(strategy_report PRIVATE funnelras_test_support funnelras_warnings)

# The map set against a SCOTS-style winning domain on the same cells:
# `build/bench/winning_domain SCENARIO.json MAP.json [SPEED] [TAU]`.
if(TARGET funnelras_codec)
  add_executable(winning_domain winning_domain.cpp)
  target_link_libraries(winning_domain PRIVATE funnelras::codec funnelras_warnings)
endif()

# Renderer: a 1024 × 768 snapshot of paper-fig per GL backend, `build/bench/render_bench`.
if(TARGET funnelras_render)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE funnelras::render funnelras_test_support
                        benchmark::benchmark funnelras_warnings)
endif()

# Soak of `funnelras serve`: `bench/soak.sh [SECONDS] [CLIENTS]` starts a server and runs this.
if(TARGET funnelras_http)
  add_executable(soak soak.cpp)
  target_link_libraries(soak PRIVATE funnelras::http funnelras_warnings)
  target_compile_definitions(soak PRIVATE
    FUNNELRAS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  if(FUNNELRAS_BUILD_TESTS)
    # A short soak in the normal suite: 20 s, 4 clients, every answer checked. Memory is the
    # long run's to judge (bench/soak.sh 300 8): 15 s after a 5 s warm-up is only noise.
    add_test(NAME soak_short COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh 20 4)
    set_tests_properties(soak_short PROPERTIES
      ENVIRONMENT "FUNNELRAS=$<TARGET_FILE:funnelras>;SOAK=$<TARGET_FILE:soak>;SOAK_FLAGS=--warmup 5 --max-rss-growth 50"
      LABELS soak TIMEOUT 120)
  endif()
endif()
