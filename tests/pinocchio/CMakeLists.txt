# Cross-checks against Pinocchio, used header-only (its algorithms compile with our flags, no parser needed:
# the test builds its Pinocchio models programmatically). Skipped, visibly, when Pinocchio is not found.
#
# UNIDYN_PINOCCHIO_PREFIX (top-level cache variable) points to an install prefix, e.g. the pin wheel's
# .../site-packages/cmeel.prefix. It is appended to CMAKE_PREFIX_PATH in this directory only. The prefix also
# carries its own urdfdom, Boost and coal, which Pinocchio's config looks up: a urdfdom the top level already
# found is reused (its config is included once), and one it did not find stays not found (see below), so the
# urdf component never switches to the wheel's copy. Boost and coal are used by nothing else here.

set(_unidyn_pin_skip_msg
    "SKIPPED: Pinocchio not found (set UNIDYN_PINOCCHIO_PREFIX to the pin wheel's cmeel.prefix)")

if(UNIDYN_PINOCCHIO_PREFIX)
  list(APPEND CMAKE_PREFIX_PATH "${UNIDYN_PINOCCHIO_PREFIX}")
endif()
# Pinocchio's config looks Boost up with FindBoost, which warns that it does not know the wheel's Boost 1.90
set(Boost_NO_WARN_NEW_VERSIONS ON)
# Where the top level did not find urdfdom (or its dependencies), Pinocchio's config would cache the prefix's
# copy and the next configure would give the urdf component that one: keep the top level's answer.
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

if(pinocchio_FOUND AND TARGET pinocchio::pinocchio_headers)
  message(STATUS "unidyn: Pinocchio ${pinocchio_VERSION} found (${pinocchio_DIR}): cross-checks enabled")
  # as unidyn_test(), but the ctest entry is named after the topic (pinocchio_kinematics)
  add_executable(test_pinocchio_kinematics test_pinocchio_kinematics.cpp)
  # imported targets' include directories are SYSTEM includes: Pinocchio's and Boost's headers do not get
  # our -Wall -Wextra -Wpedantic (-Werror); our own code does
  target_link_libraries(test_pinocchio_kinematics PRIVATE unidyn::unidyn unidyn_catch_main unidyn_dev_flags
                                                          pinocchio::pinocchio_headers)
  target_include_directories(test_pinocchio_kinematics PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  add_test(NAME pinocchio_kinematics COMMAND test_pinocchio_kinematics)
  # pinocchio_headers links Boost::serialization (a shared library of the prefix); the build RPATH finds it,
  # the environment is for runs that strip it
  get_filename_component(_unidyn_pin_prefix "${pinocchio_DIR}/../../.." ABSOLUTE)
  set_tests_properties(pinocchio_kinematics PROPERTIES
                       ENVIRONMENT "LD_LIBRARY_PATH=${_unidyn_pin_prefix}/lib:${_unidyn_pin_prefix}/lib64")
else()
  message(STATUS "unidyn: ${_unidyn_pin_skip_msg}")
  if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.29)
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/pinocchio_skipped.cmake
         "message(\"${_unidyn_pin_skip_msg}\")\ncmake_language(EXIT 77)\n")
    add_test(NAME pinocchio_kinematics COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_BINARY_DIR}/pinocchio_skipped.cmake)
  else()
    add_test(NAME pinocchio_kinematics COMMAND sh -c "echo \"${_unidyn_pin_skip_msg}\"; exit 77")
  endif()
  set_tests_properties(pinocchio_kinematics PROPERTIES SKIP_RETURN_CODE 77)
endif()
