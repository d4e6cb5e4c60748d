# Assembly benchmark (issue 7): the paper's Sec. V sweep (scenario x robots x method x seed) with
# OMPL logs, a CSV, Markdown tables and plots. Included from benchmarks/CMakeLists.txt with
# include(${CMAKE_CURRENT_SOURCE_DIR}/assembly.cmake); paths are relative to this file.
if(TARGET stamp::tamp)
  # MakespanBound.cpp and AssemblyBenchmarkOptions.cpp are also compiled into tests/benchmarks
  # (tests/CMakeLists.txt).
  # AssemblyBenchmarkOptions.cpp too (its command line, with the planner flags of stamp_tools).
  add_executable(assembly_benchmark ${CMAKE_CURRENT_LIST_DIR}/assembly_benchmark.cpp
                                    ${CMAKE_CURRENT_LIST_DIR}/AssemblyBenchmarkOptions.cpp
                                    ${CMAKE_CURRENT_LIST_DIR}/MakespanBound.cpp)
  target_link_libraries(assembly_benchmark PRIVATE stamp::tamp stamp_tools stamp_warnings)
  target_compile_definitions(assembly_benchmark PRIVATE
    STAMP_BENCHMARK_SOURCE_DIR="${CMAKE_CURRENT_LIST_DIR}")
endif()

# An independent geometry check of plan files (tracker issue 29): FCL on the true shapes at fine
# time steps, its own sampling and depth measure (see the file's header).
if(TARGET stamp::tamp)
  add_executable(plan_penetration ${CMAKE_CURRENT_LIST_DIR}/plan_penetration.cpp)
  target_link_libraries(plan_penetration PRIVATE stamp::tamp stamp_warnings)
endif()
