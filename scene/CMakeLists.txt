# stamp::scene — robots from URDF (urdfdom), kinematics + Jacobians (Eigen), collision world (FCL),
# timelines of planned trajectories and part poses (paper Eq. 2). Knows nothing of OMPL planners.
find_package(urdfdom REQUIRED)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)

file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(SCENE_SOURCES)
  add_library(scene ${SCENE_SOURCES})
  add_library(stamp::scene ALIAS scene)
  set_target_properties(scene PROPERTIES EXPORT_NAME scene OUTPUT_NAME stamp_scene POSITION_INDEPENDENT_CODE ON)
  target_include_directories(scene PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(scene PUBLIC Eigen3::Eigen fcl ${urdfdom_LIBRARIES}
                        PRIVATE ${ASSIMP_LIBRARIES} $<BUILD_INTERFACE:stamp_warnings>
                        # TinyXML (urdfdom's XML parser) for the URDF pre-check that gives clear errors
                        urdfdom::urdfdom_model)
  target_include_directories(scene SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
  target_compile_definitions(scene PRIVATE STAMP_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources")
  install(TARGETS scene EXPORT stampTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/stamp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(STAMP_HAS_SCENE ON PARENT_SCOPE)
endif()
