# The cost of one space-time collision query against a fully planned scene, per number of robots
# (tracker issue 25, item 2). Included from benchmarks/CMakeLists.txt; paths relative to this file.
if(TARGET stamp::tamp)
  add_executable(scene_query_benchmark ${CMAKE_CURRENT_LIST_DIR}/scene_query_benchmark.cpp)
  target_link_libraries(scene_query_benchmark PRIVATE stamp::tamp stamp_warnings)
endif()
