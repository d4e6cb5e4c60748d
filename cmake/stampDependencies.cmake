# Shared by the build tree and the installed stampConfig.cmake.
# Debian's OMPL 1.5.2 config sets variables only; wrap them in an imported target so that
# stamp's exported targets can name it.
include(CMakeFindDependencyMacro)
if(NOT TARGET stamp_deps::ompl)
  find_dependency(ompl)
  find_dependency(Eigen3)
  find_dependency(Boost COMPONENTS serialization filesystem system)
  add_library(stamp_deps::ompl INTERFACE IMPORTED)
  set_target_properties(stamp_deps::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES};Eigen3::Eigen;Boost::boost")
endif()
