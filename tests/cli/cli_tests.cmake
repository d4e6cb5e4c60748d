# SPDX-License-Identifier: BSD-3-Clause
# Tests of the `stamp` command (included by tests/CMakeLists.txt): every exit code, one clear
# message per bad input and no output directory then, a tiny scene planned, validated, tampered.
set(cli_dir ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set(cli_work ${CMAKE_CURRENT_BINARY_DIR}/cli)

# stamp_cli_test(name EXPECT_RC rc ARGS a|b|c [KEY value]...): KEY = the options of run_cli.cmake.
function(stamp_cli_test name)
  cmake_parse_arguments(T "ONE_LINE_ERR" "EXPECT_RC;ARGS;EXPECT_ERR;EXPECT_OUT;CLEAN;ABSENT;PRESENT;FOREIGN;STALE;TAMPER_IN;TAMPER_OUT;EXPECT_OPTION;WORKDIR"
                        "FIXTURES_SETUP;FIXTURES_REQUIRED" ${ARGN})
  set(defs -DSTAMP=$<TARGET_FILE:stamp> "-DARGS=${T_ARGS}" -DEXPECT_RC=${T_EXPECT_RC})
  foreach(key EXPECT_ERR EXPECT_OUT CLEAN ABSENT PRESENT FOREIGN STALE TAMPER_IN TAMPER_OUT EXPECT_OPTION WORKDIR)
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
  EXPECT_ERR "--robot-order: unknown robot order 'nearest' \\(known: availability, arrival, readiness\\)")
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
# A relative --out whose folders do not exist yet (the README's stamp_out/wall in a fresh clone).
stamp_cli_test(plan_relative_out EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|1|--seed|2|--out|stamp_out/tiny
  WORKDIR ${cli_work}/relative CLEAN ${cli_work}/relative
  PRESENT ${cli_work}/relative/stamp_out/tiny/plan.json|${cli_work}/relative/stamp_out/tiny/schedule.svg
  EXPECT_OUT "status: solved.*validation: plan valid")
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
stamp_cli_test(validate_plan EXPECT_RC 0 ARGS validate|${cli_work}/out_tiny EXPECT_OUT "plan valid"
  FIXTURES_REQUIRED cli_tiny_plan)
stamp_cli_test(validate_tampered_plan EXPECT_RC 1 ARGS validate|${cli_work}/tampered.json
  TAMPER_IN ${cli_work}/out_tiny/plan.json TAMPER_OUT ${cli_work}/tampered.json
  EXPECT_OUT "plan invalid: .*velocity" FIXTURES_REQUIRED cli_tiny_plan)
stamp_cli_test(validate_unreadable EXPECT_RC 2 ARGS validate|${cli_dir}/tiny_tower.yaml ONE_LINE_ERR
  EXPECT_ERR "tiny_tower.yaml:[0-9]+: malformed JSON")
stamp_cli_test(validate_missing EXPECT_RC 2 ARGS validate|${cli_work}/no_such_plan.json ONE_LINE_ERR
  EXPECT_ERR "no_such_plan.json: no such file")
# validate --time-step may only make the check finer than the default: a coarser step (which once
# called a plan valid that drove one robot through another between its samples), zero, a negative
# step, nan and a step giving more than 1e8 samples are bad input naming the flag and the value.
foreach(step 1000 0.02 0 -1 nan 1e-9)
  string(MAKE_C_IDENTIFIER "${step}" id)
  stamp_cli_test(validate_time_step_${id} EXPECT_RC 2 ARGS validate|${cli_work}/out_tiny|--time-step|${step} ONE_LINE_ERR
    EXPECT_ERR "--time-step [-0-9.ena+]+: " FIXTURES_REQUIRED cli_tiny_plan)
endforeach()
stamp_cli_test(validate_finer_time_step EXPECT_RC 0 ARGS validate|${cli_work}/out_tiny|--time-step|0.001
  EXPECT_OUT "plan valid" FIXTURES_REQUIRED cli_tiny_plan)
# validate --threads shares the sweep (the one-thread report); outside [0, 64] it is bad input.
stamp_cli_test(validate_threads EXPECT_RC 0 ARGS validate|${cli_work}/out_tiny|--time-step|0.0005|--threads|3
  EXPECT_OUT "plan valid" FIXTURES_REQUIRED cli_tiny_plan)
stamp_cli_test(validate_threads_bad EXPECT_RC 2 ARGS validate|${cli_work}/out_tiny|--threads|65 ONE_LINE_ERR
  EXPECT_ERR "--threads: " FIXTURES_REQUIRED cli_tiny_plan)

# The README's main job: the default scene (wall, 36 bricks, 4 mobile manipulators, seed 1) plans,
# validates, and writes its outputs (about a minute of planning).
stamp_cli_test(default_scene EXPECT_RC 0 ARGS plan|wall|--robots|4|--seed|1|-q|--out|${cli_work}/out_default
  CLEAN ${cli_work}/out_default PRESENT ${cli_work}/out_default/plan.json EXPECT_OUT "status: solved")
set_tests_properties(cli_default_scene PROPERTIES TIMEOUT 900)

# Scene-file properties no planning can fix, rejected at load: exit 2, one line naming the file,
# line, column, the field and the parts, and no output directory (issue 27).
foreach(case
    "overlapping_goals|overlapping_goals.yaml:11:[0-9]+: building.parts\\[1\\].goal: overlaps part 'b1' by 4 cm"
    "goal_below_ground|goal_below_ground.yaml:11:[0-9]+: building.parts\\[1\\].goal: part 'sunk' reaches 5 cm below the ground"
    "goal_out_of_reach|goal_out_of_reach.yaml:12:[0-9]+: building.parts\\[2\\].goal: no robot that can place reaches the goal of part 'top'"
    "floating_part|floating_part.yaml:11:[0-9]+: building.parts\\[1\\].goal: nothing supports part 'floating'"
    "unconnected_part|unconnected_part.yaml:12:[0-9]+: building.parts\\[2\\].goal: nothing supports part 'b3'.*building.edges"
    "huge_part|huge_part.yaml:10:[0-9]+: building.parts\\[0\\].shape: part 'b1' is 1e\\+300 m long"
    "duplicate_part_name|duplicate_part_name.yaml:11:[0-9]+: building.parts\\[1\\].name: part name 'b1' already used by building.parts\\[0\\]"
    "empty_part_name|empty_part_name.yaml:11:[0-9]+: building.parts\\[1\\].name: a part name must not be empty"
    "nul_in_name|nul_in_name.yaml:10:[0-9]+: building.parts\\[0\\].name: holds a NUL byte")
  string(REPLACE "|" ";" case "${case}")
  list(GET case 0 scene)
  list(GET case 1 expected)
  stamp_cli_test(scene_check_${scene} EXPECT_RC 2 ARGS plan|${cli_dir}/bad/${scene}.yaml|--out|${cli_work}/out_check_${scene}
    CLEAN ${cli_work}/out_check_${scene} ABSENT ${cli_work}/out_check_${scene} ONE_LINE_ERR
    EXPECT_ERR "^stamp: error: .*${expected}")
endforeach()

# Command-line errors name the flag and the value, before any planning (one line on stderr: no
# "planning ..." line), and leave no output directory.
stamp_cli_test(unknown_command EXPECT_RC 2 ARGS frob ONE_LINE_ERR EXPECT_ERR "unknown command 'frob'")
stamp_cli_test(negative_seed EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--seed|-1|--out|${cli_work}/out_seed
  CLEAN ${cli_work}/out_seed ABSENT ${cli_work}/out_seed ONE_LINE_ERR EXPECT_ERR "--seed -1: expected a whole number >= 0")
stamp_cli_test(huge_seed EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--seed|18446744073709551616|--out|${cli_work}/out_seed2
  CLEAN ${cli_work}/out_seed2 ABSENT ${cli_work}/out_seed2 ONE_LINE_ERR EXPECT_ERR "--seed 18446744073709551616: larger than")
stamp_cli_test(tiny_csv_step EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--csv-step|1e-9|--out|${cli_work}/out_csv
  CLEAN ${cli_work}/out_csv ABSENT ${cli_work}/out_csv ONE_LINE_ERR EXPECT_ERR "--csv-step: must be in .0.001, 60. s, got 1e-09")
stamp_cli_test(huge_csv_step EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--csv-step|1e9|--out|${cli_work}/out_csv2
  CLEAN ${cli_work}/out_csv2 ABSENT ${cli_work}/out_csv2 ONE_LINE_ERR EXPECT_ERR "--csv-step: must be in .0.001, 60. s, got 1e\\+09")
stamp_cli_test(nan_time_limit EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--time-limit|nan|--out|${cli_work}/out_nan
  CLEAN ${cli_work}/out_nan ABSENT ${cli_work}/out_nan ONE_LINE_ERR EXPECT_ERR "--time-limit: must be > 0 s.*got nan")
stamp_cli_test(bad_robots_value EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--robots|two|--out|${cli_work}/out_two
  CLEAN ${cli_work}/out_two ABSENT ${cli_work}/out_two ONE_LINE_ERR EXPECT_ERR "--robots.*two")
# The output directory is checked before planning: a file in the way, a folder no one can write.
file(MAKE_DIRECTORY ${cli_work})
file(WRITE ${cli_work}/a_file "not a directory\n")
stamp_cli_test(out_under_a_file EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--out|${cli_work}/a_file/out
  ONE_LINE_ERR EXPECT_ERR "--out .*a_file/out: .*a_file is not a directory")
stamp_cli_test(out_not_writable EXPECT_RC 2 ARGS plan|${cli_dir}/tiny_tower.yaml|--out|/proc/stamp_out
  ABSENT /proc/stamp_out ONE_LINE_ERR EXPECT_ERR "--out /proc/stamp_out: cannot write in /proc")

# A run killed while writing left its temporary folder (.<out>.tmp-<pid>) behind: the next run
# into the same place removes those whose process is gone (pid 999999999 is above any pid_max).
stamp_cli_test(stale_temporary EXPECT_RC 0 ARGS plan|${cli_dir}/tiny_tower.yaml|--parts|1|-q|--out|${cli_work}/out_stale
  CLEAN ${cli_work}/out_stale STALE ${cli_work}/.out_stale.tmp-999999999 PRESENT ${cli_work}/out_stale/plan.json
  EXPECT_OUT "status: solved")

# A user's own robot: by the path of its URDF in the scene file, and by name with --robot-path;
# `stamp validate` re-reads the plan (continuous and planar joints round-trip).
stamp_cli_test(own_robot_by_path EXPECT_RC 0 ARGS plan|${cli_dir}/own_robot.yaml|--seed|1|-q|--out|${cli_work}/out_own
  CLEAN ${cli_work}/out_own PRESENT ${cli_work}/out_own/plan.json
  EXPECT_OUT "status: solved.*robots: planar_arm1 \\(planar_arm.*validation: plan valid" FIXTURES_SETUP cli_own_plan)
stamp_cli_test(own_robot_validate EXPECT_RC 0 ARGS validate|${cli_work}/out_own EXPECT_OUT "plan valid"
  FIXTURES_REQUIRED cli_own_plan)
stamp_cli_test(own_robot_by_name EXPECT_RC 0 ARGS plan|${cli_dir}/own_robot_by_name.yaml|--robot-path|${cli_work}|--robot-path|${cli_dir}/own_robot|-q|--out|${cli_work}/out_own_name
  CLEAN ${cli_work}/out_own_name PRESENT ${cli_work}/out_own_name/plan.json EXPECT_OUT "status: solved.*validation: plan valid")
stamp_cli_test(own_robot_needs_path EXPECT_RC 2 ARGS plan|${cli_dir}/own_robot_by_name.yaml|--out|${cli_work}/out_own_none
  CLEAN ${cli_work}/out_own_none ABSENT ${cli_work}/out_own_none ONE_LINE_ERR
  EXPECT_ERR "own_robot_by_name.yaml:[0-9]+:[0-9]+: robots\\[0\\].type: unknown robot type 'planar_arm'")
stamp_cli_test(bad_robot_path EXPECT_RC 2 ARGS plan|${cli_dir}/own_robot_by_name.yaml|--robot-path|${cli_work}/no_such_dir|--out|${cli_work}/out_own_bad
  CLEAN ${cli_work}/out_own_bad ABSENT ${cli_work}/out_own_bad ONE_LINE_ERR EXPECT_ERR "--robot-path .*no_such_dir: not a directory")

# `stamp robot check`: every shipped robot and the tests' own, with its reach envelope.
foreach(robot mobile_manipulator iiwa_mobile tower_crane panda)
  stamp_cli_test(robot_check_${robot} EXPECT_RC 0 ARGS robot|check|${PROJECT_SOURCE_DIR}/resources/robots/${robot}.urdf
    EXPECT_OUT "robot ${robot} .*joints: [0-9]+ moving.*speed [0-9.]+ (rad|m)/s.*end effectors:.*reach of '[a-z_]+' \\(20000 samples.*tool height -?[0-9.]+ \\.\\. [0-9.]+ m, radius from the base [0-9.]+ \\.\\. [0-9.]+ m.*self-collision: [0-9]+ link pairs checked.*problems: none")
endforeach()
stamp_cli_test(robot_check_own EXPECT_RC 0 ARGS robot|check|${cli_dir}/own_robot/planar_arm.urdf
  EXPECT_OUT "base_yaw: continuous, limits none \\(unbounded\\).*lift: prismatic.*wrist: continuous")
stamp_cli_test(robot_check_broken EXPECT_RC 2 ARGS robot|check|${cli_dir}/own_robot/broken_arm.urdf ONE_LINE_ERR
  EXPECT_OUT "problem: .*broken_arm.urdf:7: joint 'elbow': revolute joint has no <limit>")
stamp_cli_test(robot_check_not_xml EXPECT_RC 2 ARGS robot|check|${cli_dir}/tiny_tower.yaml ONE_LINE_ERR
  EXPECT_OUT "problem: .*tiny_tower.yaml: malformed XML")
