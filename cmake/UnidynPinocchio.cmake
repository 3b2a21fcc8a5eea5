# Pinocchio, for the cross-checks (tests/pinocchio) and the comparison benchmark (bench/), from the prefix in
# UNIDYN_PINOCCHIO_PREFIX (e.g. the pin wheel's .../site-packages/cmeel.prefix). Included by the top level after
# its own dependencies are found, so that its imported targets are visible in every subdirectory.
#
# The prefix also carries its own urdfdom, console_bridge, Boost and coal, which Pinocchio's config looks up. The
# prefix is on CMAKE_PREFIX_PATH only while Pinocchio is found, so nothing found later picks the wheel's copies;
# a urdfdom the top level already found is reused (its config is included once), and one it did not find stays
# not found, so the urdf component never switches to the wheel's copy.
set(UNIDYN_PINOCCHIO_FOUND OFF)
if(UNIDYN_PINOCCHIO_PREFIX)
  set(_unidyn_pin_saved_prefix_path "${CMAKE_PREFIX_PATH}")
  list(APPEND CMAKE_PREFIX_PATH "${UNIDYN_PINOCCHIO_PREFIX}")
  # Pinocchio's config looks Boost up with FindBoost, which warns that it does not know the wheel's Boost 1.90
  set(Boost_NO_WARN_NEW_VERSIONS ON)
  set(_unidyn_pin_keep urdfdom_DIR urdfdom_headers_DIR console_bridge_DIR)
  foreach(_var IN LISTS _unidyn_pin_keep)
    set(_unidyn_pin_had_${_var} "${${_var}}")
  endforeach()
  find_package(pinocchio CONFIG QUIET)
  foreach(_var IN LISTS _unidyn_pin_keep)
    if(NOT _unidyn_pin_had_${_var} AND NOT "${${_var}}" STREQUAL "${_unidyn_pin_had_${_var}}")
      set(${_var} "${_var}-NOTFOUND" CACHE PATH "" FORCE)
    endif()
  endforeach()
  set(CMAKE_PREFIX_PATH "${_unidyn_pin_saved_prefix_path}")
  if(pinocchio_FOUND AND TARGET pinocchio::pinocchio_headers)
    set(UNIDYN_PINOCCHIO_FOUND ON)
    get_filename_component(UNIDYN_PINOCCHIO_ROOT "${pinocchio_DIR}/../../.." ABSOLUTE)
    message(STATUS "unidyn: Pinocchio ${pinocchio_VERSION} found (${pinocchio_DIR})")
    # pinocchio::pinocchio_parsers links urdfdom::urdf_parser, a target of the wheel's urdfdom config. The top
    # level found Debian's urdfdom first, and its config (included once, and kept by the guard above) has no such
    # target: stand in for it with the wheel's own libraries, which libpinocchio_parsers.so needs (DT_NEEDED)
    # anyway. Only pinocchio_parsers links it (tests/pinocchio's oracle process); unidyn::urdf keeps Debian's.
    if(TARGET pinocchio::pinocchio_parsers AND NOT TARGET urdfdom::urdf_parser)
      add_library(urdfdom::urdf_parser INTERFACE IMPORTED)
      set(_unidyn_pin_urdfdom_libs "")
      foreach(_lib urdfdom_model urdfdom_sensor urdfdom_world)
        if(EXISTS "${UNIDYN_PINOCCHIO_ROOT}/lib/lib${_lib}.so")
          list(APPEND _unidyn_pin_urdfdom_libs "${UNIDYN_PINOCCHIO_ROOT}/lib/lib${_lib}.so")
        endif()
      endforeach()
      set_target_properties(urdfdom::urdf_parser PROPERTIES INTERFACE_LINK_LIBRARIES "${_unidyn_pin_urdfdom_libs}")
      if(EXISTS "${UNIDYN_PINOCCHIO_ROOT}/include/urdfdom")
        set_target_properties(urdfdom::urdf_parser PROPERTIES
                              INTERFACE_INCLUDE_DIRECTORIES "${UNIDYN_PINOCCHIO_ROOT}/include/urdfdom")
      endif()
    endif()
  else()
    message(STATUS "unidyn: Pinocchio not found in UNIDYN_PINOCCHIO_PREFIX=${UNIDYN_PINOCCHIO_PREFIX}")
  endif()
endif()
