# Microbenchmark of the scene collision world (issue 3), Google Benchmark. Included from
# benchmarks/CMakeLists.txt with include(${CMAKE_CURRENT_SOURCE_DIR}/scene_collision.cmake);
# paths are taken relative to this file so the include location does not matter.
if(TARGET stamp::scene)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(scene_collision_benchmark ${CMAKE_CURRENT_LIST_DIR}/scene_collision_benchmark.cpp)
    target_link_libraries(scene_collision_benchmark PRIVATE stamp::scene benchmark::benchmark stamp_warnings)
    target_compile_definitions(scene_collision_benchmark PRIVATE
      STAMP_RESOURCE_DIR="${CMAKE_CURRENT_LIST_DIR}/../resources")
  else()
    message(STATUS "Google Benchmark not found: scene_collision_benchmark is not built")
  endif()
endif()
