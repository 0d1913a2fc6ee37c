cmake_minimum_required(VERSION 3.20)
project(funnelras VERSION 0.1.0 LANGUAGES CXX)

option(FUNNELRAS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FUNNELRAS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FUNNELRAS_BUILD_SERVER "Build the codec, the CLI and the HTTP server" ON)
option(FUNNELRAS_BUILD_BROWSER_TESTS "Run the browser tests (node, npm ci in web/, Debian chromium)" ON)
option(FUNNELRAS_BUILD_RENDER "Build the off-screen renderer (snapshot PNGs; OSMesa or EGL)" ON)
option(FUNNELRAS_BUILD_FUZZ "Build the libFuzzer targets of fuzz/ (clang; instruments every target)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Sanitizers for every target, tests included: -DFUNNELRAS_SANITIZE=address,undefined (the
# `asan` preset). Any report is fatal, so a sanitizer finding fails the test that hit it.
set(FUNNELRAS_SANITIZE "" CACHE STRING
    "Comma-separated -fsanitize= list for the whole build, e.g. address,undefined")
if(FUNNELRAS_SANITIZE)
  add_compile_options(-fsanitize=${FUNNELRAS_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FUNNELRAS_SANITIZE})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports std::regex internals (in cpp-httplib) as maybe uninitialized once ASan
    # instruments them; the same code is clean without sanitizers.
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

# libFuzzer: every target gets coverage instrumentation and ASan/UBSan (any report fatal);
# only the fuzz targets link the fuzzer's main (fuzz/CMakeLists.txt).
if(FUNNELRAS_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FUNNELRAS_BUILD_FUZZ needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}; "
                        "configure with -DCMAKE_CXX_COMPILER=clang++ or use scripts/fuzz.sh")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings on and clean, for every target of ours.
add_library(funnelras_warnings INTERFACE)
target_compile_options(funnelras_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wconversion -Wsign-conversion
                       -Wdouble-promotion -Wformat=2)

# Unity builds (-DCMAKE_UNITY_BUILD=ON, as scripts/test.sh builds): a target's files compiled in
# batches, so that Eigen, nlohmann_json and cpp-httplib are parsed and their templates
# instantiated once a batch instead of once a file. Measured on this 2-core machine, quiet: the
# Release build of release_checks (GCC, no precompiled headers) 372 -> 121 s; the sanitizer build
# (clang, which has them) 1,060 -> 776 s of CPU.
# Two things only a batch shows: cpp-httplib's <resolv.h> defines a macro `_res` that breaks Eigen
# headers included after it (each batch includes Eigen first, and so does each list of precompiled
# headers, which comes before it), and GCC's -Wsubobject-linkage,
# meant for headers, fires on a file's own anonymous types once the file is included in a batch.
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16 CACHE STRING "Files a unity batch holds")
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(funnelras_warnings INTERFACE -Wno-subobject-linkage)
endif()

# Precompiled headers: the third-party headers every file of a target includes (Eigen,
# nlohmann_json, cpp-httplib, GoogleTest) parse in 1.5 to 2 s each. A target names them once
# and its files reuse the parsed form: the clang (asan) build 473 -> 381 s. Clang only: GCC 12
# then reports libstdc++'s inlined string copies as overflows (-Wstringop-overflow,
# -Warray-bounds: the system header's silence is lost), and its Release build gained 24 s.
option(FUNNELRAS_PCH "Precompile the heavy third-party headers of each target (clang)" ON)
function(funnelras_precompile target)
  if(FUNNELRAS_PCH AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.71 REQUIRED)  # header-only: Boost.Odeint

add_subdirectory(engine)
if(FUNNELRAS_BUILD_RENDER)
  # GL contexts without a display: OSMesa and/or EGL (surfaceless); at least one is needed.
  # glcorearb.h (libgl-dev) declares the GL 3.3 entry points, loaded at run time.
  find_package(PNG REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FUNNELRAS_OSMESA IMPORTED_TARGET osmesa)
  pkg_check_modules(FUNNELRAS_EGL IMPORTED_TARGET egl)
  find_path(FUNNELRAS_GLCOREARB_DIR GL/glcorearb.h REQUIRED)
  if(NOT FUNNELRAS_OSMESA_FOUND AND NOT FUNNELRAS_EGL_FOUND)
    message(FATAL_ERROR "FUNNELRAS_BUILD_RENDER needs OSMesa (libosmesa6-dev) or EGL "
                        "(libegl-dev); install one or configure with -DFUNNELRAS_BUILD_RENDER=OFF")
  endif()
  add_subdirectory(engine/render)
endif()
if(FUNNELRAS_BUILD_SERVER)
  find_package(nlohmann_json 3.10 REQUIRED)
  add_subdirectory(server)
endif()

# Shared by the suites and the benchmarks, compiled once: the tests' helpers, the seeded arena
# families and the independent oracle (tests/test_util, tests/arenas, tests/oracle).
if(FUNNELRAS_BUILD_TESTS OR FUNNELRAS_BUILD_BENCH)
  add_library(funnelras_test_support STATIC tests/test_util.cpp tests/arenas.cpp
              tests/oracle/oracle.cpp)
  target_include_directories(funnelras_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(funnelras_test_support PUBLIC funnelras::engine Boost::boost
                        PRIVATE funnelras_warnings)
endif()

if(FUNNELRAS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(FUNNELRAS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The fuzz targets (FUNNELRAS_BUILD_FUZZ), and with the tests a replay of their corpus that
# needs no libFuzzer (any compiler).
if(FUNNELRAS_BUILD_FUZZ OR (FUNNELRAS_BUILD_TESTS AND FUNNELRAS_BUILD_SERVER))
  add_subdirectory(fuzz)
endif()

# What scripts/test.sh builds in Release: the programs, the benchmarks and the suites that run
# there only (the oracle over 1000 arenas, the browser tests, the soak). Every other suite runs
# once, in the one sanitizer build (the `asan` preset).
add_custom_target(release_checks)
foreach(target funnelras oracle_tests export_tests engine_bench codec_bench strategy_report render_bench soak)
  if(TARGET ${target})
    add_dependencies(release_checks ${target})
  endif()
endforeach()

# Each unity batch begins with Eigen (see above), in every target of the project.
function(funnelras_unity_prelude dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      set_property(TARGET ${target} PROPERTY UNITY_BUILD_CODE_BEFORE_INCLUDE "#include <Eigen/Dense>")
    endif()
  endforeach()
  get_property(subdirectories DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirectories})
    funnelras_unity_prelude(${sub})
  endforeach()
endfunction()
if(CMAKE_UNITY_BUILD)
  funnelras_unity_prelude(${PROJECT_SOURCE_DIR})
endif()
