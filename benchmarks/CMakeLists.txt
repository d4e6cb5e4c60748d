# Benchmarks built on ompl::tools::Benchmark; logs are in OMPL's format (ompl_benchmark_statistics
# turns them into an SQLite database for Planner Arena).
add_executable(ompl_st_benchmark ompl_st_benchmark.cpp)
target_link_libraries(ompl_st_benchmark PRIVATE ompl_st_demo_problems stamp_warnings)

# scene microbenchmarks (Google Benchmark): kinematics, collision and distance queries.
if(TARGET stamp::scene)
  include(${CMAKE_CURRENT_SOURCE_DIR}/scene.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/scene_collision.cmake)
endif()

# keyframes (Eq. 4) solve times and success rates per robot type on the wall scenario.
if(TARGET stamp::keyframes)
  include(${CMAKE_CURRENT_SOURCE_DIR}/keyframes.cmake)
endif()

# the paper's assembly sweep (Tables I-II, Figs. 8, 9, 11, 12): stamp against fixed-time sampling.
include(${CMAKE_CURRENT_SOURCE_DIR}/assembly.cmake)

# one space-time collision query's cost against M planned robots (issue 25).
include(${CMAKE_CURRENT_SOURCE_DIR}/scene_query.cmake)

# TrajectorySmoother's L-BFGS and banded-QP methods on the same inputs: CPU and cost ratio.
if(TARGET stamp::tamp)
  add_executable(smoother_benchmark smoother_benchmark.cpp)
  target_link_libraries(smoother_benchmark PRIVATE stamp::tamp stamp_warnings)
endif()
