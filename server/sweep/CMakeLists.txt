# Sweeps: the "where it works" map, Algorithm 1 from every cell of a grid (map_sweep.h), and its
# format funnel-ras-map/1 (map_json.h); the robustness study, each start's controller under
# seeded perturbations (robustness_study.h), and its format funnel-ras-robustness/1
# (robustness_json.h); on a pool of threads (parallel_for.h), in shards
# (shard.h), written one item a line (sweep_file.h). Used by the command line (map, merge,
# robustness) and by the server's jobs.
find_package(Threads REQUIRED)
add_library(funnelras_sweep STATIC
  map_json.cpp
  map_sweep.cpp
  parallel_for.cpp
  robustness_json.cpp
  robustness_study.cpp
  sweep_file.cpp
)
add_library(funnelras::sweep ALIAS funnelras_sweep)
target_include_directories(funnelras_sweep PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(funnelras_sweep PUBLIC funnelras::codec funnelras::export Threads::Threads
                      PRIVATE funnelras_warnings)
