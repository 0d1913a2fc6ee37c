add_library(funnelras_engine
  src/error.cpp
  src/param_table.cpp
  src/geometry.cpp
  src/model.cpp
  src/scenario.cpp
  src/arena_bounds.cpp
  src/problem.cpp
  src/funnel.cpp
  src/controller.cpp
  src/simulate.cpp
  src/hit.cpp
  src/run_context.cpp
  src/iterate.cpp
  src/paper.cpp
  src/projection.cpp
  src/search.cpp
  src/guide.cpp
  src/guided.cpp
  src/leg.cpp
  src/input_limit.cpp
  src/synthesize.cpp
  src/verify.cpp
  src/clearance.cpp
  src/thinning.cpp
  src/robustness.cpp
  src/statistics.cpp
)
add_library(funnelras::engine ALIAS funnelras_engine)
target_include_directories(funnelras_engine
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(funnelras_engine PUBLIC cxx_std_20)
# Threads: Synthesize runs the starts side by side (SynthesisOptions::threads).
find_package(Threads REQUIRED)
target_link_libraries(funnelras_engine PUBLIC Eigen3::Eigen Threads::Threads PRIVATE Boost::boost funnelras_warnings)
set_target_properties(funnelras_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
funnelras_precompile(funnelras_engine <Eigen/Dense> <vector> <string> <optional> <functional>)
