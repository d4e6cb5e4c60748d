# stamp::keyframes — mode-switch (keyframe) optimization of a subproblem, the paper's Eq. 4, with
# NLopt: pick / place / retract / handover configurations solved jointly. Depends only on
# stamp::scene (and NLopt, Eigen); tamp glues it to the space-time planner (ompl_st).
find_package(NLopt REQUIRED)

file(GLOB KEYFRAMES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(KEYFRAMES_SOURCES AND TARGET stamp::scene)
  add_library(keyframes ${KEYFRAMES_SOURCES})
  add_library(stamp::keyframes ALIAS keyframes)
  set_target_properties(keyframes PROPERTIES EXPORT_NAME keyframes OUTPUT_NAME stamp_keyframes POSITION_INDEPENDENT_CODE ON)
  target_include_directories(keyframes PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(keyframes PUBLIC stamp::scene Eigen3::Eigen
                        PRIVATE NLopt::nlopt $<BUILD_INTERFACE:stamp_warnings>)
  install(TARGETS keyframes EXPORT stampTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/stamp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(STAMP_HAS_KEYFRAMES ON PARENT_SCOPE)
endif()
