# stamp::tamp — the glue layer (paper Sec. IV-A, IV-D, V): problems, buildings and the assembly
# graph (Eq. 6), the planner (Alg. 1 and 2) on top of ompl_st, scene and keyframes, the smoother
# and the independent plan validator. The only layer that depends on all the others.
if(NOT TARGET stamp::scene OR NOT TARGET stamp::keyframes OR NOT TARGET stamp::ompl_st)
  return()
endif()
file(GLOB TAMP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tamp ${TAMP_SOURCES})
add_library(stamp::tamp ALIAS tamp)
set_target_properties(tamp PROPERTIES EXPORT_NAME tamp OUTPUT_NAME stamp_tamp POSITION_INDEPENDENT_CODE ON)
target_include_directories(tamp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# scene, keyframes and ompl_st types appear in the public headers (Shape, TaskKind, planner options).
target_link_libraries(tamp PUBLIC stamp::scene stamp::keyframes stamp::ompl_st Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:stamp_warnings>)
# The robot models and scenes of resources/, found by resourceDirectory(): $STAMP_RESOURCE_DIR,
# else the installed copy next to the running program (<prefix>/<bindir>/../<datadir>/stamp/
# resources), else this source tree, else the configured install location.
target_compile_definitions(tamp PRIVATE
  STAMP_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
  STAMP_INSTALL_RESOURCE_SUBDIR="${CMAKE_INSTALL_DATADIR}/stamp/resources"
  STAMP_INSTALL_RESOURCE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/stamp/resources")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stamp/resources)
find_package(NLopt REQUIRED)  # TrajectorySmoother (Sec. IV-C smoothing); private, not in headers
target_link_libraries(tamp PRIVATE NLopt::nlopt)
include(report/Report.cmake)  # report.html: vendored three.js and the page, compiled in
# Scene files (SceneFile.cpp); private, not in headers. plan.json uses the header-only nlohmann-json.
find_package(yaml-cpp REQUIRED)
target_link_libraries(tamp PRIVATE yaml-cpp)
target_compile_definitions(tamp PRIVATE STAMP_VERSION="${PROJECT_VERSION}")
install(TARGETS tamp EXPORT stampTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/stamp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Writes a building's parts (goal + start boxes) as CSV, for plots and inspection; not installed.
add_executable(building_dump tools/building_dump.cpp)
target_link_libraries(building_dump PRIVATE stamp::tamp stamp_warnings)

# The `stamp` command: plan a scene, validate a plan file, list the built-in scenes.
find_package(CLI11 CONFIG REQUIRED)
add_executable(stamp tools/stamp.cpp)
target_link_libraries(stamp PRIVATE stamp::tamp CLI11::CLI11 stamp_warnings)
install(TARGETS stamp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
