# One helper adds a GoogleTest suite and registers its tests with CTest.
function(funnelras_add_test name)
  # COST: CTest starts the costliest first, so the long suites (the oracle, the hostile
  # catalogue's timeouts) do not start last and hold up the run.
  # HEAVY: tests of the suite that run once, in Release (label `heavy`, left out of the
  # sanitizer preset like the oracle): loops over many arenas that ASan would only slow down.
  # SANITIZER_ENVIRONMENT: the tests' environment in the sanitizer build (the asan preset's own
  # otherwise).
  cmake_parse_arguments(ARG "" "LABELS;COST;SANITIZER_ENVIRONMENT" "SOURCES;LIBS;HEAVY" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                        funnelras_warnings)
  target_compile_definitions(${name} PRIVATE
    FUNNELRAS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
    FUNNELRAS_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  set(pch <gtest/gtest.h> <Eigen/Dense> <vector> <string>)
  if("funnelras::http" IN_LIST ARG_LIBS OR "funnelras::cli" IN_LIST ARG_LIBS)
    list(APPEND pch <nlohmann/json.hpp> <httplib.h>)
  elseif("funnelras::codec" IN_LIST ARG_LIBS OR "funnelras::export" IN_LIST ARG_LIBS)
    list(APPEND pch <nlohmann/json.hpp>)
  endif()
  funnelras_precompile(${name} ${pch})
  set(properties TIMEOUT 600)
  if(ARG_LABELS)
    list(APPEND properties LABELS ${ARG_LABELS})
  endif()
  if(ARG_COST)
    list(APPEND properties COST ${ARG_COST})
  endif()
  if((FUNNELRAS_SANITIZE OR FUNNELRAS_BUILD_FUZZ) AND ARG_SANITIZER_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${ARG_SANITIZER_ENVIRONMENT}")
  endif()
  if(ARG_HEAVY)
    list(JOIN ARG_HEAVY ":" heavy)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${heavy}"
                         PROPERTIES ${properties})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${heavy}"
                         PROPERTIES ${properties} LABELS heavy)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  endif()
endfunction()

funnelras_add_test(engine_tests
  SOURCES geometry_test.cpp model_test.cpp funnel_test.cpp controller_test.cpp
          simulate_test.cpp synthesize_test.cpp verify_test.cpp scenario_test.cpp
          problem_test.cpp errata_test.cpp strategy_test.cpp verdict_test.cpp
  LIBS funnelras_test_support)

# The guide is private to the engine: its test reads engine/src.
funnelras_add_test(guide_tests SOURCES guide_test.cpp guided_test.cpp
                   LIBS funnelras_test_support)
target_include_directories(guide_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)

if(FUNNELRAS_BUILD_SERVER)
  # The suites that talk to a real server share its helpers (tests/server_util), compiled once.
  add_library(funnelras_test_server STATIC server_util.cpp)
  target_link_libraries(funnelras_test_server PUBLIC funnelras::http GTest::gtest
                        PRIVATE funnelras_warnings)
  target_compile_definitions(funnelras_test_server PRIVATE
    FUNNELRAS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  # Eigen before cpp-httplib, as in every header list: <resolv.h> (through httplib.h) defines a
  # macro `_res` that breaks Eigen headers parsed after it (a unity batch of clang's showed it).
  funnelras_precompile(funnelras_test_server <Eigen/Dense> <nlohmann/json.hpp> <httplib.h>)

  funnelras_add_test(codec_tests
    SOURCES codec_test.cpp examples_test.cpp result_write_test.cpp legs_codec_test.cpp
    LIBS funnelras::codec funnelras::http funnelras_test_support)
  target_compile_definitions(codec_tests PRIVATE FUNNELRAS_CLI="$<TARGET_FILE:funnelras>"
                             FUNNELRAS_PROJECT_VERSION="${PROJECT_VERSION}")
  add_dependencies(codec_tests funnelras)
  if(TARGET funnelras_snapshot)
    # The CLI's snapshot subcommand is built: test it rather than its "not built" message.
    target_compile_definitions(codec_tests PRIVATE FUNNELRAS_HAVE_RENDER)
  endif()

  funnelras_add_test(server_tests
    SOURCES server_test.cpp connection_test.cpp stream_test.cpp session_test.cpp map_test.cpp
            robustness_test.cpp
    LIBS funnelras::cli funnelras_test_server)
  # map_test.cpp and robustness_test.cpp drive their subcommands through their headers.
  target_include_directories(server_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/cli)
  # map_test.cpp also drives the server's job store, connection_test.cpp its CPU slots (private headers
  # of the http library).
  target_include_directories(server_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/http)
  # The contract test checks answers against the OpenAPI document's schemas with a real JSON
  # Schema 2020-12 validator: tests/validate_json.py on Debian's python3 and python3-jsonschema
  # (scripts/install-deps.sh), which /usr/bin/python3 sees whatever else is first on PATH.
  find_program(FUNNELRAS_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(FUNNELRAS_PYTHON3 python3 REQUIRED)
  target_compile_definitions(server_tests PRIVATE
    FUNNELRAS_PYTHON="${FUNNELRAS_PYTHON3}"
    FUNNELRAS_VALIDATE_JSON="${CMAKE_CURRENT_SOURCE_DIR}/validate_json.py")

  # The real server against a catalogue of hostile requests over raw sockets.
  funnelras_add_test(hostile_http_tests
    SOURCES hostile_http_test.cpp
    LIBS funnelras::http funnelras_test_server
    COST 500)

  # Extreme but valid numbers through decode, synthesis under the server's budget, encode.
  funnelras_add_test(hostile_numbers_tests
    SOURCES hostile_numbers_test.cpp
    LIBS funnelras::http funnelras_fuzz_check)
endif()

# Browser tests: the page served by the real `funnelras serve` in Debian's headless chromium,
# driven by playwright-core (a devDependency of web/; scripts/test.sh runs `npm ci` there).
# One CTest test per file (each file starts its own server and browser), so that CTest runs
# them side by side with the oracle; the files with the most tests start first.
if(FUNNELRAS_BUILD_BROWSER_TESTS AND TARGET funnelras)
  file(GLOB browser_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/browser/*.test.mjs)
  foreach(file ${browser_files})
    get_filename_component(stem ${file} NAME_WE)
    file(STRINGS ${file} browser_cases REGEX "^test\\(")
    list(LENGTH browser_cases count)
    math(EXPR cost "100 + 40 * ${count}")
    add_test(NAME browser_${stem}
             COMMAND node --test ${file}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(browser_${stem} PROPERTIES
      ENVIRONMENT "FUNNELRAS_BIN=$<TARGET_FILE:funnelras>;FUNNELRAS_BROWSER_OUT=${CMAKE_BINARY_DIR}/browser"
      TIMEOUT 900 COST ${cost} LABELS browser)
  endforeach()
endif()

if(FUNNELRAS_BUILD_RENDER)
  # Under CTest, LeakSanitizer's own tracer crashes at exit after a render test has passed
  # ("Tracer caught signal 11 ... LeakSanitizer has encountered a fatal error", every time for
  # SizesFromOnePixelToTheBound/osmesa; never when the test is run by hand): the renderer's
  # tests run under ASan and UBSan without the leak check. The preset's other options, as
  # CMakePresets.json sets them.
  funnelras_add_test(render_tests
    SOURCES render_test.cpp golden.cpp
    LIBS funnelras::render funnelras_test_support
    SANITIZER_ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1")
  # The backend test reaches the context factories (a library that cannot be loaded), the text
  # test the font's sizes; the text test's own FreeType draws the words the legend should hold.
  target_include_directories(render_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/render/src)
  target_link_libraries(render_tests PRIVATE PkgConfig::FUNNELRAS_FREETYPE)
  if(TARGET funnelras_snapshot)
    # `funnelras snapshot --map` and the font's absence through the command, in process.
    funnelras_add_test(snapshot_tests
      SOURCES snapshot_map_test.cpp snapshot_legs_test.cpp golden.cpp
      LIBS funnelras::cli funnelras_test_server funnelras_test_support
      SANITIZER_ENVIRONMENT
        "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1")
    target_include_directories(snapshot_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/cli)
    # snapshot_legs_test.cpp reads the scene the renderer builds (engine/render/src's scene.h).
    target_include_directories(snapshot_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/render/src)
  endif()
endif()

# The independent oracle (tests/oracle/) the engine is checked against, with the seeded arena
# families (tests/arenas.h), and the property suite over 300 random arenas. Label `oracle`:
# run once, in Release (the sanitizer preset leaves it out; under ASan the property suite alone
# took 5 minutes).
funnelras_add_test(oracle_tests
  SOURCES oracle_test.cpp property_test.cpp
  LIBS funnelras_test_support
  LABELS oracle
  COST 1000)

# The exported C controller (funnelras export) compiled by gcc as C99 and run against the
# engine: every example and 50 property-suite arenas, in double and in float (those two loops
# are `heavy`: Release only).
if(FUNNELRAS_BUILD_SERVER)
  find_program(FUNNELRAS_GCC gcc REQUIRED)
  funnelras_add_test(export_tests
    SOURCES export_test.cpp
    LIBS funnelras::export funnelras::codec funnelras_test_support
    HEAVY ExportTest.DoubleMatchesTheEngine ExportTest.Float32MatchesTheEngineLoosely
    COST 300)
  target_compile_definitions(export_tests PRIVATE
    FUNNELRAS_GCC="${FUNNELRAS_GCC}"
    FUNNELRAS_EXPORT_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/export")
endif()

# examples/deploy: a C program closing the loop with a header exported from paper-fig.json.
if(FUNNELRAS_BUILD_SERVER)
  add_test(NAME deploy_example
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/deploy_example.sh $<TARGET_FILE:funnelras>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deploy)
  set_tests_properties(deploy_example PROPERTIES TIMEOUT 300)
endif()
