find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per layer, one source file per unit under tests/<layer>/.
function(stamp_add_test_suite name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main stamp_warnings)
  target_compile_definitions(${name} PRIVATE STAMP_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

stamp_add_test_suite(ompl_st_tests ompl_st stamp::ompl_st ompl_st_demo_problems)
if(TARGET stamp::scene)
  stamp_add_test_suite(scene_tests scene stamp::scene)
endif()
if(TARGET stamp::keyframes)
  stamp_add_test_suite(keyframes_tests keyframes stamp::keyframes)
endif()
if(TARGET stamp::tamp)
  stamp_add_test_suite(tamp_tests tamp stamp::tamp)
  # A few tests exercise tamp's internal helpers (tamp/planner/src, not installed).
  target_include_directories(tamp_tests PRIVATE ${PROJECT_SOURCE_DIR}/tamp/planner/src)
endif()
# The assembly benchmark's makespan lower bound (benchmarks/MakespanBound.cpp) and command line
# (AssemblyBenchmarkOptions.cpp), built here from their sources so that the tests run with or
# without STAMP_BUILD_BENCHMARKS.
if(TARGET stamp::tamp)
  stamp_add_test_suite(benchmark_tests benchmarks stamp::tamp stamp_tools)
  target_sources(benchmark_tests PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks/MakespanBound.cpp
                                         ${PROJECT_SOURCE_DIR}/benchmarks/AssemblyBenchmarkOptions.cpp)
  target_include_directories(benchmark_tests PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
endif()
# The command lines' shared parts (tamp/tools: the planner flags, `stamp plan`'s options).
if(TARGET stamp_tools)
  stamp_add_test_suite(tools_tests tools stamp_tools)
endif()
# The `stamp` command (tests/cli): exit codes, messages, no partial output, validate.
if(TARGET stamp)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.cmake)
endif()

# The installed package must be usable by another CMake project: install this build into a
# scratch prefix, then configure, build and run tests/consumer against it.
if(NOT STAMP_SANITIZE)
  add_test(NAME installed_package_consumer
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DDATADIR=${CMAKE_INSTALL_DATADIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_check
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_consumer.cmake)
  set_tests_properties(installed_package_consumer PROPERTIES TIMEOUT 600)
endif()

# report.html in headless Chromium (tests/report): report_fixture plans a 3-part tower and writes
# the page, browser_test.sh runs its self-test. Skipped (exit 77), not failed, when chromium is not
# installed or the library was built without three.js (tamp/report/Report.cmake).
if(TARGET stamp::tamp)
  add_executable(report_fixture report/report_fixture.cpp)
  target_link_libraries(report_fixture PRIVATE stamp::tamp stamp_warnings)
  add_test(NAME report_browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/browser_test.sh $<TARGET_FILE:report_fixture>
            ${CMAKE_CURRENT_BINARY_DIR}/report_browser)
  set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

# The assembly benchmark's OMPL logs (benchmarks/assembly.cmake) parse with Debian's
# ompl_benchmark_statistics: a 2-part tower, one robot, both methods, then the SQLite runs table
# must hold both runs, solved and validated. Skipped (77) without ompl_benchmark_statistics.
if(STAMP_BUILD_BENCHMARKS AND TARGET stamp::tamp)
  add_test(NAME assembly_benchmark_log
    COMMAND sh -c "set -e; rm -rf \"$1\"; \"$0\" --scenarios tower --robots 1 --seeds 1 --parts 2 --time-limit 120 --no-plots --out \"$1\" >/dev/null; test -s \"$1/tower_m1.log\"; test -s \"$1/summary.md\"; command -v ompl_benchmark_statistics >/dev/null || exit 77; ompl_benchmark_statistics \"$1/tower_m1.log\" -d \"$1/runs.db\" >/dev/null; n=$(/usr/bin/python3 -c 'import sqlite3, sys; print(sqlite3.connect(sys.argv[1]).execute(\"select count(*), sum(solved), sum(validated), count(makespan_ratio) from runs\").fetchone())' \"$1/runs.db\"); echo \"runs (count, solved, validated, with ratio): $n\"; test \"$n\" = '(2, 2, 2, 2)'"
            $<TARGET_FILE:assembly_benchmark> ${CMAKE_CURRENT_BINARY_DIR}/assembly_log)
  set_tests_properties(assembly_benchmark_log PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  # merge --recompute-bound reads a runs CSV from before the order-free columns (the tower rows of
  # the sweep) and writes both bounds: on the 15-slab tower with 10 robots the support chains
  # raise the bound above the order-free one, with one robot never below it.
  add_test(NAME assembly_benchmark_bounds
    COMMAND sh -c "set -e; rm -rf \"$1\"; mkdir -p \"$1/in\"; cp \"$2\" \"$1/in/runs.csv\"; \"$0\" merge --recompute-bound --no-plots --out \"$1/out\" \"$1/in\" >/dev/null; /usr/bin/python3 -c 'import csv, sys; rows = list(csv.DictReader(open(sys.argv[1]))); ten = [r for r in rows if r[\"robots\"] == \"10\"]; assert ten and all(float(r[\"lower_bound_s\"]) > 1.1 * float(r[\"order_free_bound_s\"]) for r in ten); assert all(float(r[\"lower_bound_s\"]) >= float(r[\"order_free_bound_s\"]) for r in rows); assert all(float(r[\"makespan_ratio\"]) < float(r[\"order_free_ratio\"]) for r in ten); print(len(rows), \"rows\")' \"$1/out/runs.csv\"; grep -q 'order-free bound' \"$1/out/summary.md\""
            $<TARGET_FILE:assembly_benchmark> ${CMAKE_CURRENT_BINARY_DIR}/assembly_bounds
            ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/fixtures/assembly_tower_runs.csv)
  set_tests_properties(assembly_benchmark_bounds PROPERTIES TIMEOUT 120)
  # A planner flag out of its range: exit 2, one line naming the flag, the range and the value (the
  # same rule as `stamp plan`'s, tests/tools), before anything is written.
  add_test(NAME assembly_benchmark_bad_flag
    COMMAND sh -c "rm -rf \"$1\"; err=$(\"$0\" --range-scale 1.5 --out \"$1\" 2>&1 >/dev/null); rc=$?; echo \"$err\"; test $rc -eq 2 && test \"$err\" = 'assembly_benchmark: error: --range-scale: must be in (0, 1], got 1.5 (see assembly_benchmark --help)' && test ! -e \"$1\""
            $<TARGET_FILE:assembly_benchmark> ${CMAKE_CURRENT_BINARY_DIR}/assembly_bad_flag)
endif()
# The figures (benchmarks/plot_assembly.py, matplotlib): drawn from a small fixture, the tower rows
# (both methods, m = 1 ... 10, seeds 1-3) of the sweep in benchmarks/results/assembly_sweep_runs.csv.
# Skipped (77) without python3-matplotlib.
add_test(NAME assembly_plots
  COMMAND sh -c "set -e; /usr/bin/python3 -c 'import matplotlib' 2>/dev/null || exit 77; rm -rf \"$2\"; mkdir -p \"$2\"; /usr/bin/python3 \"$1/plot_assembly.py\" \"$3\" \"$2\"; test -s \"$2/assembly_tower_makespan.png\"; test -s \"$2/assembly_tower_compute.png\"; test ! -e \"$2/assembly_wall_compute.png\""
          plots ${PROJECT_SOURCE_DIR}/benchmarks ${CMAKE_CURRENT_BINARY_DIR}/assembly_plots
          ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/fixtures/assembly_tower_runs.csv)
set_tests_properties(assembly_plots PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
