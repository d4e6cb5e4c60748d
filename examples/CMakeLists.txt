# Example programs: scripted experiments from C++ (built by the normal build, run by CTest).
add_executable(custom_scene custom_scene.cpp)
target_link_libraries(custom_scene PRIVATE stamp::tamp stamp_warnings)
if(STAMP_BUILD_TESTS)
  # This directory is added before the top level enables testing; its tests need it enabled here.
  enable_testing()
  add_test(NAME example_custom_scene COMMAND custom_scene ${CMAKE_CURRENT_BINARY_DIR}/custom_scene_out)
  set_tests_properties(example_custom_scene PROPERTIES TIMEOUT 600)
endif()
