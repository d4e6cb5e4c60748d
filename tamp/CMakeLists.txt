# stamp::tamp — the glue layer (paper Sec. IV-A, IV-D, V), in sub-libraries, one CMake target each
# (public includes stay <stamp/tamp/X.h>); stamp::tamp links them all:
#   problem     Problem, Plan, the assembly graph (Eq. 6), task sequences, the building generators
#   validation  the independent plan validator: problem and scene only, never keyframes or ompl_st
#   io          plan.json / trajectories.csv and scene files: problem and validation
#   report      schedule.svg and report.html: problem
#   planner     Alg. 1 and 2 on top of ompl_st and keyframes, segment planning, smoothing, the
#               planner-side scene checks, plan.json of a PlanResult
#   tools/      the `stamp` command
if(NOT TARGET stamp::scene OR NOT TARGET stamp::keyframes OR NOT TARGET stamp::ompl_st)
  return()
endif()

# A tamp sub-library from <dir>/src/*.cpp with <dir>/include as its public include folder,
# installed and exported as stamp::tamp_<dir>.
function(stamp_tamp_library dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/src/*.cpp)
  set(target tamp_${dir})
  add_library(${target} ${sources})
  add_library(stamp::${target} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${target} OUTPUT_NAME stamp_${target}
                        POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${dir}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:stamp_warnings>)
  install(TARGETS ${target} EXPORT stampTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${dir}/include/stamp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# Fails the configuration when <target> links anything outside <allowed...> (direct links, the
# build's own warning flags aside): the layering of a sub-library is a build fact.
function(stamp_require_links_only target)
  get_target_property(links ${target} LINK_LIBRARIES)
  foreach(link IN LISTS links)
    if(link MATCHES "stamp_warnings")
      continue()
    endif()
    if(NOT link IN_LIST ARGN)
      message(FATAL_ERROR "${target} links ${link}; it may link only ${ARGN}")
    endif()
  endforeach()
endfunction()

# problem: scene types (shapes, robot models, trajectories) appear in its headers.
stamp_tamp_library(problem)
target_link_libraries(tamp_problem PUBLIC stamp::scene Eigen3::Eigen)
# The robot models and scenes of resources/, found by resourceDirectory(): $STAMP_RESOURCE_DIR,
# else the installed copy next to the running program (<prefix>/<bindir>/../<datadir>/stamp/
# resources), else this source tree, else the configured install location.
target_compile_definitions(tamp_problem PRIVATE
  STAMP_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
  STAMP_INSTALL_RESOURCE_SUBDIR="${CMAKE_INSTALL_DATADIR}/stamp/resources"
  STAMP_INSTALL_RESOURCE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/stamp/resources")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stamp/resources)

# validation: independent of the planner by construction.
stamp_tamp_library(validation)
target_link_libraries(tamp_validation PUBLIC stamp::tamp_problem stamp::scene)
stamp_require_links_only(tamp_validation stamp::tamp_problem stamp::scene)

# io: scene files with yaml-cpp (private), plan.json with the header-only nlohmann-json.
find_package(yaml-cpp REQUIRED)
stamp_tamp_library(io)
target_link_libraries(tamp_io PUBLIC stamp::tamp_problem stamp::tamp_validation PRIVATE yaml-cpp)
target_compile_definitions(tamp_io PRIVATE STAMP_VERSION="${PROJECT_VERSION}")
stamp_require_links_only(tamp_io stamp::tamp_problem stamp::tamp_validation yaml-cpp)

# report: schedule.svg and report.html (the page and three.js compiled in: report/ReportAssets.cmake).
stamp_tamp_library(report)
target_link_libraries(tamp_report PUBLIC stamp::tamp_problem)
include(report/ReportAssets.cmake)

# planner: Alg. 1 and 2; scene, keyframes and ompl_st types appear in its headers (options).
find_package(NLopt REQUIRED)  # TrajectorySmoother (Sec. IV-C smoothing); private, not in headers
find_package(Threads REQUIRED)  # WorkerPool: collision checks shared among threads
stamp_tamp_library(planner)
target_link_libraries(tamp_planner
  PUBLIC stamp::tamp_problem stamp::tamp_validation stamp::tamp_io stamp::keyframes stamp::ompl_st
  PRIVATE NLopt::nlopt Threads::Threads)

# stamp::tamp: everything above, for programs and projects that use the whole glue layer.
add_library(tamp INTERFACE)
add_library(stamp::tamp ALIAS tamp)
set_target_properties(tamp PROPERTIES EXPORT_NAME tamp)
target_link_libraries(tamp INTERFACE stamp::tamp_problem stamp::tamp_validation stamp::tamp_io
                                     stamp::tamp_report stamp::tamp_planner)
install(TARGETS tamp EXPORT stampTargets)

# Writes a building's parts (goal + start boxes) as CSV, for plots and inspection; not installed.
add_executable(building_dump tools/building_dump.cpp)
target_link_libraries(building_dump PRIVATE stamp::tamp_problem stamp_warnings)

# The command lines' shared parts (not installed): the planner flags, defined once for `stamp plan`
# and the assembly benchmark (PlannerFlags), and the `plan` subcommand (PlanCommand).
find_package(CLI11 CONFIG REQUIRED)
add_library(stamp_tools STATIC tools/src/PlannerFlags.cpp tools/src/PlanCommand.cpp)
target_include_directories(stamp_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools/include)
target_link_libraries(stamp_tools PUBLIC stamp::tamp CLI11::CLI11 PRIVATE stamp_warnings)

# The `stamp` command: plan a scene, validate a plan file, list the built-in scenes.
add_executable(stamp tools/stamp.cpp)
target_link_libraries(stamp PRIVATE stamp_tools stamp_warnings)
install(TARGETS stamp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
