# Keyframe optimizer benchmark (issue 4): median / p90 time of one successful pick + place + retract
# solve (restarts included) and the success rate per robot type on the wall scenario and the two-arm
# stack. A plain timing program (percentiles of whole solves, not a microbenchmark loop). It takes
# the buildings from tamp (the keyframes library itself does not depend on tamp).
if(TARGET stamp::keyframes AND TARGET stamp::tamp)
  add_executable(keyframes_benchmark ${CMAKE_CURRENT_LIST_DIR}/keyframes_benchmark.cpp)
  target_link_libraries(keyframes_benchmark PRIVATE stamp::keyframes stamp::tamp stamp_warnings)
  target_compile_definitions(keyframes_benchmark PRIVATE STAMP_RESOURCE_DIR="${CMAKE_CURRENT_LIST_DIR}/../resources")
endif()
