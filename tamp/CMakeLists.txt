# stamp::tamp — the glue layer (paper Sec. IV-A, IV-D, V). First slice: building models and the
# assembly graph with the ordering heuristic (Eq. 6); pure geometry, no planning yet.
if(NOT TARGET stamp::scene)
  return()  # tamp needs scene (its geometry types)
endif()
file(GLOB TAMP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tamp ${TAMP_SOURCES})
add_library(stamp::tamp ALIAS tamp)
set_target_properties(tamp PROPERTIES EXPORT_NAME tamp OUTPUT_NAME stamp_tamp POSITION_INDEPENDENT_CODE ON)
target_include_directories(tamp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# scene for its geometry types (Shape, PlacedShape) in the public headers.
target_link_libraries(tamp PUBLIC stamp::scene Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:stamp_warnings>)
find_package(NLopt REQUIRED)  # TrajectorySmoother (Sec. IV-C smoothing); private, not in headers
target_link_libraries(tamp PRIVATE NLopt::nlopt)
install(TARGETS tamp EXPORT stampTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/stamp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Writes a building's parts (goal + start boxes) as CSV, for plots and inspection; not installed.
add_executable(building_dump tools/building_dump.cpp)
target_link_libraries(building_dump PRIVATE stamp::tamp stamp_warnings)
