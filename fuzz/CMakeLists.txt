# Fuzz targets over the codec's entry points (see scripts/fuzz.sh). Each target is one source
# with LLVMFuzzerTestOneInput; with FUNNELRAS_BUILD_FUZZ it links libFuzzer's main, and with the
# tests it links replay_main.cpp instead and replays fuzz/corpus/<target>/ as a CTest test (any
# compiler), so every seed and crash reproducer stays a regression test.

add_library(funnelras_fuzz_check STATIC fuzz_check.cpp)
target_include_directories(funnelras_fuzz_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(funnelras_fuzz_check PUBLIC funnelras::engine nlohmann_json::nlohmann_json
                      PRIVATE funnelras_warnings)

if(FUNNELRAS_BUILD_FUZZ)
  # libFuzzer's LLVMFuzzerCustomMutator, so most inputs stay valid JSON; one for every target.
  add_library(funnelras_json_mutator OBJECT json_mutator.cpp)
  target_link_libraries(funnelras_json_mutator PRIVATE funnelras_fuzz_check funnelras_warnings)
endif()

function(funnelras_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  # The target's entry point, compiled once for the fuzzer and the corpus replay.
  add_library(${name}_entry OBJECT ${name}.cpp)
  target_link_libraries(${name}_entry PRIVATE ${ARG_LIBS} funnelras_fuzz_check funnelras_warnings)
  if(FUNNELRAS_BUILD_FUZZ)
    add_executable(${name} $<TARGET_OBJECTS:${name}_entry>
                   $<TARGET_OBJECTS:funnelras_json_mutator>)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} funnelras_fuzz_check funnelras_warnings)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(FUNNELRAS_BUILD_TESTS)
    add_executable(${name}_replay $<TARGET_OBJECTS:${name}_entry> replay_main.cpp)
    target_link_libraries(${name}_replay PRIVATE ${ARG_LIBS} funnelras_fuzz_check
                          funnelras_warnings)
    add_test(NAME ${name}_corpus
             COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(${name}_corpus PROPERTIES TIMEOUT 600)
  endif()
endfunction()

funnelras_add_fuzz_target(fuzz_scenario LIBS funnelras::codec)
# The result decoder lives with the snapshot route, which is built with the renderer.
if(TARGET funnelras_snapshot)
  funnelras_add_fuzz_target(fuzz_result LIBS funnelras::snapshot)
endif()
