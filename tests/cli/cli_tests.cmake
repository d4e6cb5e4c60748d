# SPDX-License-Identifier: BSD-3-Clause
# Tests of the `stamp` command (included by tests/CMakeLists.txt): every exit code, one clear
# message per bad input and no output directory then, a tiny scene planned, validated, tampered.
set(cli_dir ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set(cli_work ${CMAKE_CURRENT_BINARY_DIR}/cli)

# stamp_cli_test(name EXPECT_RC rc ARGS a|b|c [KEY value]...): KEY = the options of run_cli.cmake.
function(stamp_cli_test name)
  cmake_parse_arguments(T "ONE_LINE_ERR" "EXPECT_RC;ARGS;EXPECT_ERR;EXPECT_OUT;CLEAN;ABSENT;PRESENT;FOREIGN;TAMPER_IN;TAMPER_OUT;EXPECT_OPTION"
                        "FIXTURES_SETUP;FIXTURES_REQUIRED" ${ARGN})
  set(defs -DSTAMP=$<TARGET_FILE:stamp> "-DARGS=${T_ARGS}" -DEXPECT_RC=${T_EXPECT_RC})
  foreach(key EXPECT_ERR EXPECT_OUT CLEAN ABSENT PRESENT FOREIGN TAMPER_IN TAMPER_OUT EXPECT_OPTION)
    if(DEFINED T_${key})
      list(APPEND defs "-D${key}=${T_${key}}")
    endif()
  endforeach()
  if(T_ONE_LINE_ERR)
    list(APPEND defs -DONE_LINE_ERR=ON)
  endif()
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${cli_dir}/run_cli.cmake)
  set_tests_properties(cli_${name} PROPERTIES TIMEOUT 300)
  if(T_FIXTURES_SETUP)
    set_tests_properties(cli_${name} PROPERTIES FIXTURES_SETUP ${T_FIXTURES_SETUP})
  endif()
  if(T_FIXTURES_REQUIRED)
    set_tests_properties(cli_${name} PROPERTIES FIXTURES_REQUIRED ${T_FIXTURES_REQUIRED})
  endif()
endfunction()

stamp_cli_test(scenes EXPECT_RC 0 ARGS scenes EXPECT_OUT "tower +tower of 15.*wall +wall of 36.*two_arm_stack")
stamp_cli_test(help EXPECT_RC 0 ARGS plan|--help EXPECT_OUT "--robots")
stamp_cli_test(no_subcommand EXPECT_RC 2 ARGS "" EXPECT_ERR "stamp: error: " ONE_LINE_ERR)

# Bad input: exit 2, one line naming file:line:column and field, no output directory.
stamp_cli_test(missing_scene EXPECT_RC 2 ARGS plan|${cli_work}/no_such_scene.yaml|--out|${cli_work}/out_missing
  CLEAN ${cli_work}/out_missing ABSENT ${cli_work}/out_missing ONE_LINE_ERR
  EXPECT_ERR "^stamp: error: .*no_such_scene.yaml: no such file")
stamp_cli_test(malformed_scene EXPECT_RC 2 ARGS plan|${cli_dir}/malformed.yaml|--out|${cli_work}/out_malformed
  CLEAN ${cli_work}/out_malformed ABSENT ${cli_work}/out_malformed ONE_LINE_ERR
  EXPECT_ERR "malformed.yaml:[67]:[0-9]+: malformed YAML")
stamp_cli_test(unknown_robot_type EXPECT_RC 2 ARGS plan|${cli_dir}/unknown_robot.yaml|--out|${cli_work}/out_unknown
  CLEAN ${cli_work}/out_unknown ABSENT ${cli_work}/out_unknown ONE_LINE_ERR
  EXPECT_ERR "unknown_robot.yaml:7:11: robots\\[0\\]\\.type: unknown robot type 'ur5' \\(known: iiwa_mobile, mobile_manipulator, panda, tower_crane\\)")
stamp_cli_test(negative_robot_count EXPECT_RC 2 ARGS plan|${cli_dir}/negative_count.yaml|--out|${cli_work}/out_negative
  CLEAN ${cli_work}/out_negative ABSENT ${cli_work}/out_negative ONE_LINE_ERR
  EXPECT_ERR "negative_count.yaml:8:12: robots\\[0\\]\\.count: -3: the number of robots must be >= 1")
stamp_cli_test(negative_robots_option EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|-2|--out|${cli_work}/out_neg_opt
  CLEAN ${cli_work}/out_neg_opt ABSENT ${cli_work}/out_neg_opt ONE_LINE_ERR
  EXPECT_ERR "--robots: -2: the number of robots must be >= 1")
stamp_cli_test(unreachable_supply EXPECT_RC 2 ARGS plan|${cli_dir}/unreachable_supply.yaml|--out|${cli_work}/out_unreachable
  CLEAN ${cli_work}/out_unreachable ABSENT ${cli_work}/out_unreachable ONE_LINE_ERR
  EXPECT_ERR "unreachable_supply.yaml:3:11: supply: unreachable supply: part 'brick_0_0' starts at")
stamp_cli_test(bad_method EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--method|fast|--out|${cli_work}/out_method
  CLEAN ${cli_work}/out_method ABSENT ${cli_work}/out_method ONE_LINE_ERR
  EXPECT_ERR "--method fast: expected stamp or fixed-time")
stamp_cli_test(bad_robot_order EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--robot-order|nearest|--out|${cli_work}/out_order
  CLEAN ${cli_work}/out_order ABSENT ${cli_work}/out_order ONE_LINE_ERR
  EXPECT_ERR "--robot-order: unknown robot order 'nearest' \\(known: availability, arrival\\)")
stamp_cli_test(bad_range_scale EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--range-scale|1.5|--out|${cli_work}/out_range
  CLEAN ${cli_work}/out_range ABSENT ${cli_work}/out_range ONE_LINE_ERR
  EXPECT_ERR "--range-scale: must be in .0, 1.")
stamp_cli_test(bad_collision_resolution EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--collision-resolution|0.5|--out|${cli_work}/out_resolution
  CLEAN ${cli_work}/out_resolution ABSENT ${cli_work}/out_resolution ONE_LINE_ERR
  EXPECT_ERR "--collision-resolution: must be in .0.001, 0.1.")
stamp_cli_test(bad_arrival_improvement EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--arrival-improvement|-1|--out|${cli_work}/out_improve
  CLEAN ${cli_work}/out_improve ABSENT ${cli_work}/out_improve ONE_LINE_ERR
  EXPECT_ERR "--arrival-improvement: must be in .0, 10.")
stamp_cli_test(foreign_output_directory EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--out|${cli_work}/out_foreign
  CLEAN ${cli_work}/out_foreign FOREIGN ${cli_work}/out_foreign/notes.txt ONE_LINE_ERR
  EXPECT_ERR "holds 'notes.txt', which stamp did not write")

# No plan: exit 1 saying why, nothing written.
stamp_cli_test(infeasible EXPECT_RC 1 ARGS plan|${cli_dir}/infeasible.yaml|--out|${cli_work}/out_infeasible
  CLEAN ${cli_work}/out_infeasible ABSENT ${cli_work}/out_infeasible
  EXPECT_ERR "no plan: infeasible: .*'high'.*goal" EXPECT_OUT "status: infeasible")
stamp_cli_test(time_limit EXPECT_RC 1 ARGS plan|${cli_dir}/tiny_tower.yaml|--time-limit|0.001|--out|${cli_work}/out_time
  CLEAN ${cli_work}/out_time ABSENT ${cli_work}/out_time EXPECT_ERR "no plan: time_limit")

# A plan: exit 0 with its files (report.html only where three.js was vendored); stamp validate accepts it, rejects it tampered, and cannot read junk.
stamp_cli_test(plan_tiny EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--seed|2|--out|${cli_work}/out_tiny
  CLEAN ${cli_work}/out_tiny
  PRESENT ${cli_work}/out_tiny/plan.json|${cli_work}/out_tiny/trajectories.csv|${cli_work}/out_tiny/schedule.svg
  EXPECT_OUT "status: solved.*makespan: [0-9.]+ s.compute time: keyframes [0-9.]+ s, path planning [0-9.]+ s, post-processing [0-9.]+ s, validation [0-9.]+ s, total [0-9.]+ s.*validation: plan valid"
  FIXTURES_SETUP cli_tiny_plan)
stamp_cli_test(plan_from_above EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--place-from-above|--out|${cli_work}/out_above
  CLEAN ${cli_work}/out_above PRESENT ${cli_work}/out_above/plan.json EXPECT_OUT "status: solved.*validation: plan valid")
stamp_cli_test(plan_full_range EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--range-scale|1|--out|${cli_work}/out_full_range
  CLEAN ${cli_work}/out_full_range PRESENT ${cli_work}/out_full_range/plan.json EXPECT_OUT "status: solved.*validation: plan valid"
  EXPECT_OPTION "${cli_work}/out_full_range/plan.json|range_scale|^1(\\.0*)?$")
stamp_cli_test(plan_collision_resolution EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--collision-resolution|0.01|--out|${cli_work}/out_resolution_ok
  CLEAN ${cli_work}/out_resolution_ok PRESENT ${cli_work}/out_resolution_ok/plan.json EXPECT_OUT "status: solved.*validation: plan valid"
  EXPECT_OPTION "${cli_work}/out_resolution_ok/plan.json|collision_resolution|^0\\.010*$")
stamp_cli_test(plan_arrival_improvement EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--arrival-improvement|2|--out|${cli_work}/out_arrival
  CLEAN ${cli_work}/out_arrival PRESENT ${cli_work}/out_arrival/plan.json EXPECT_OUT "status: solved.*validation: plan valid"
  EXPECT_OPTION "${cli_work}/out_arrival/plan.json|arrival_improvement|^2(\\.0*)?$")
stamp_cli_test(plan_full_yaw_samples EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--full-yaw-samples|--out|${cli_work}/out_full_yaw
  CLEAN ${cli_work}/out_full_yaw PRESENT ${cli_work}/out_full_yaw/plan.json EXPECT_OUT "status: solved.*validation: plan valid"
  EXPECT_OPTION "${cli_work}/out_full_yaw/plan.json|window_yaw_samples|^OFF$")
stamp_cli_test(validate_plan EXPECT_RC 0 ARGS validate|${cli_work}/out_tiny EXPECT_OUT "plan valid"
  FIXTURES_REQUIRED cli_tiny_plan)
stamp_cli_test(validate_tampered_plan EXPECT_RC 1 ARGS validate|${cli_work}/tampered.json
  TAMPER_IN ${cli_work}/out_tiny/plan.json TAMPER_OUT ${cli_work}/tampered.json
  EXPECT_OUT "plan invalid: .*velocity" FIXTURES_REQUIRED cli_tiny_plan)
stamp_cli_test(validate_unreadable EXPECT_RC 2 ARGS validate|${cli_dir}/tiny_tower.yaml ONE_LINE_ERR
  EXPECT_ERR "tiny_tower.yaml:[0-9]+: malformed JSON")
stamp_cli_test(validate_missing EXPECT_RC 2 ARGS validate|${cli_work}/no_such_plan.json ONE_LINE_ERR
  EXPECT_ERR "no_such_plan.json: no such file")

# The README's main job: the default scene (wall, 36 bricks, 4 mobile manipulators, seed 1) plans,
# validates, and writes its outputs (about a minute of planning).
stamp_cli_test(default_scene EXPECT_RC 0 ARGS plan|wall|--robots|4|--seed|1|-q|--out|${cli_work}/out_default
  CLEAN ${cli_work}/out_default PRESENT ${cli_work}/out_default/plan.json EXPECT_OUT "status: solved")
set_tests_properties(cli_default_scene PROPERTIES TIMEOUT 900)
