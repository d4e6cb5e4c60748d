# ompl_st: space-time planning for OMPL (paper Sec. IV-C, Alg. 3, Eq. 5).
# Depends on OMPL (+ Boost, Eigen) only, so other projects can use it as a drop-in planner.
file(GLOB OMPL_ST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ompl_st ${OMPL_ST_SOURCES})
add_library(stamp::ompl_st ALIAS ompl_st)
set_target_properties(ompl_st PROPERTIES EXPORT_NAME ompl_st POSITION_INDEPENDENT_CODE ON)
target_include_directories(ompl_st PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ompl_st PUBLIC stamp_deps::ompl PRIVATE $<BUILD_INTERFACE:stamp_warnings>)
target_compile_features(ompl_st PUBLIC cxx_std_17)

install(TARGETS ompl_st EXPORT stampTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ompl_st DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Demo problems (1-D, 2-D door, 7-D arm, ...) shared by the demo, the tests and the benchmarks.
file(GLOB OMPL_ST_DEMO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/demos/problems/*.cpp)
if(OMPL_ST_DEMO_SOURCES)
  add_library(ompl_st_demo_problems STATIC ${OMPL_ST_DEMO_SOURCES})
  target_include_directories(ompl_st_demo_problems PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/demos)
  target_link_libraries(ompl_st_demo_problems PUBLIC ompl_st PRIVATE stamp_warnings)
endif()

if(TARGET ompl_st_demo_problems AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/demos/ompl_st_demo.cpp)
  add_executable(ompl_st_demo demos/ompl_st_demo.cpp)
  target_link_libraries(ompl_st_demo PRIVATE ompl_st_demo_problems stamp_warnings)
endif()
