# One helper adds a GoogleTest suite and registers its tests with CTest.
function(funnelras_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                        funnelras_warnings)
  target_compile_definitions(${name} PRIVATE
    FUNNELRAS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
    FUNNELRAS_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

funnelras_add_test(engine_tests
  SOURCES geometry_test.cpp model_test.cpp funnel_test.cpp controller_test.cpp
          simulate_test.cpp synthesize_test.cpp verify_test.cpp scenario_test.cpp
          errata_test.cpp property_test.cpp strategy_test.cpp test_util.cpp
  LIBS funnelras::engine)

if(FUNNELRAS_BUILD_SERVER)
  funnelras_add_test(codec_tests
    SOURCES codec_test.cpp examples_test.cpp test_util.cpp
    LIBS funnelras::codec)
  target_compile_definitions(codec_tests PRIVATE FUNNELRAS_CLI="$<TARGET_FILE:funnelras>")
  add_dependencies(codec_tests funnelras)

  funnelras_add_test(server_tests
    SOURCES server_test.cpp
    LIBS funnelras::http)
endif()
