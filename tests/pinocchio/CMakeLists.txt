# Cross-checks against Pinocchio. Skipped, visibly, when Pinocchio (or what a check needs) is not found.
#
# pinocchio_kinematics, pinocchio_dynamics: Pinocchio used header-only (its algorithms compile with our flags, no
#   parser needed: the tests build their Pinocchio models programmatically, with support/pinocchio/mirror.hpp).
# pinocchio_closed_chain: the closed-chain forward dynamics against constraintDynamics, header-only as well.
# pinocchio_urdf: unidyn's URDF import against Pinocchio's compiled parser on example-robot-data's robots, in two
#   processes (see below).
#
# Pinocchio is found by the top level (cmake/UnidynPinocchio.cmake) from UNIDYN_PINOCCHIO_PREFIX.

set(_unidyn_pin_skip_msg
    "SKIPPED: Pinocchio not found (set UNIDYN_PINOCCHIO_PREFIX to the pin wheel's cmeel.prefix)")

# unidyn_pinocchio_skipped(NAME MESSAGE): a ctest entry that prints MESSAGE and is reported as skipped.
function(unidyn_pinocchio_skipped name msg)
  message(STATUS "unidyn: ${name}: ${msg}")
  if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.29)
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}_skipped.cmake "message(\"${msg}\")\ncmake_language(EXIT 77)\n")
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_BINARY_DIR}/${name}_skipped.cmake)
  else()
    add_test(NAME ${name} COMMAND sh -c "echo \"${msg}\"; exit 77")
  endif()
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

if(pinocchio_FOUND AND TARGET pinocchio::pinocchio_headers)
  message(STATUS "unidyn: Pinocchio ${pinocchio_VERSION} found (${pinocchio_DIR}): cross-checks enabled")
  # as unidyn_test(), but the ctest entry is named after the topic (pinocchio_kinematics)
  add_executable(test_pinocchio_kinematics test_pinocchio_kinematics.cpp)
  # imported targets' include directories are SYSTEM includes: Pinocchio's and Boost's headers do not get
  # our -Wall -Wextra -Wpedantic (-Werror); our own code does
  target_link_libraries(test_pinocchio_kinematics PRIVATE unidyn::unidyn unidyn_catch_main unidyn_dev_flags
                                                          pinocchio::pinocchio_headers)
  # tests/ for support/random_model.hpp; the project root for support/pinocchio/mirror.hpp (shared with bench/)
  target_include_directories(test_pinocchio_kinematics PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR})
  add_test(NAME pinocchio_kinematics COMMAND test_pinocchio_kinematics)
  # pinocchio_headers links Boost::serialization (a shared library of the prefix); the build RPATH finds it,
  # the environment is for runs that strip it
  get_filename_component(_unidyn_pin_prefix "${pinocchio_DIR}/../../.." ABSOLUTE)
  set_tests_properties(pinocchio_kinematics PROPERTIES
                       ENVIRONMENT "LD_LIBRARY_PATH=${_unidyn_pin_prefix}/lib:${_unidyn_pin_prefix}/lib64")

  # the dynamics on the same programmatic models (the mirror), header-only too
  add_executable(test_pinocchio_dynamics test_pinocchio_dynamics.cpp)
  target_link_libraries(test_pinocchio_dynamics PRIVATE unidyn::unidyn unidyn_catch_main unidyn_dev_flags
                                                        pinocchio::pinocchio_headers)
  target_include_directories(test_pinocchio_dynamics PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR})
  add_test(NAME pinocchio_dynamics COMMAND test_pinocchio_dynamics)
  set_tests_properties(pinocchio_dynamics PROPERTIES
                       ENVIRONMENT "LD_LIBRARY_PATH=${_unidyn_pin_prefix}/lib:${_unidyn_pin_prefix}/lib64")

  # the forward dynamics' AD derivatives (algorithm/derivatives.hpp) against computeABADerivatives, header-only too;
  # one lean translation unit (only aba-derivatives of Pinocchio's algorithms)
  add_executable(test_pinocchio_derivatives test_pinocchio_derivatives.cpp)
  target_link_libraries(test_pinocchio_derivatives PRIVATE unidyn::unidyn unidyn_catch_main unidyn_dev_flags
                                                           pinocchio::pinocchio_headers)
  target_include_directories(test_pinocchio_derivatives PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR})
  add_test(NAME pinocchio_derivatives COMMAND test_pinocchio_derivatives)
  set_tests_properties(pinocchio_derivatives PROPERTIES
                       ENVIRONMENT "LD_LIBRARY_PATH=${_unidyn_pin_prefix}/lib:${_unidyn_pin_prefix}/lib64")

  # closed-chain forward dynamics (cooperative/) against constraintDynamics, header-only too: the space robot on
  # the mirror, and Baxter loaded by unidyn::urdf (Debian's urdfdom; header-only Pinocchio links no urdfdom of its
  # own) where urdfdom and example-robot-data are there, else that test case reports itself skipped
  add_executable(test_pinocchio_closed_chain test_pinocchio_closed_chain.cpp)
  target_link_libraries(test_pinocchio_closed_chain PRIVATE unidyn::unidyn unidyn_catch_main unidyn_dev_flags
                                                            pinocchio::pinocchio_headers)
  target_include_directories(test_pinocchio_closed_chain PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR})
  if(TARGET unidyn::urdf AND EXISTS "${_unidyn_pin_prefix}/share/example-robot-data/robots/baxter_description")
    target_link_libraries(test_pinocchio_closed_chain PRIVATE unidyn::urdf)
    # unidyn::urdf brings Debian's urdfdom and console_bridge (libconsole_bridge.so.1.0); the wheel's lib/, on the
    # run path for Boost::serialization (which pinocchio_headers links), has a console_bridge of the same soname,
    # so CMake cannot order a safe build RPATH and warns. The run path is set explicitly instead (the wheel's lib/
    # only): Debian's urdfdom then gets the wheel's console_bridge, as it does under the LD_LIBRARY_PATH below. One
    # urdfdom (Debian's: header-only Pinocchio has none) and one console_bridge in the process: the test prints
    # which and checks that there is one of each.
    set_target_properties(test_pinocchio_closed_chain PROPERTIES BUILD_WITH_INSTALL_RPATH ON
                          INSTALL_RPATH "${_unidyn_pin_prefix}/lib")
    target_compile_definitions(test_pinocchio_closed_chain PRIVATE
                               UNIDYN_PIN_ROBOTS="${_unidyn_pin_prefix}/share/example-robot-data/robots")
  endif()
  add_test(NAME pinocchio_closed_chain COMMAND test_pinocchio_closed_chain)
  set_tests_properties(pinocchio_closed_chain PROPERTIES
                       ENVIRONMENT "LD_LIBRARY_PATH=${_unidyn_pin_prefix}/lib:${_unidyn_pin_prefix}/lib64")
else()
  unidyn_pinocchio_skipped(pinocchio_kinematics "${_unidyn_pin_skip_msg}")
  unidyn_pinocchio_skipped(pinocchio_dynamics "${_unidyn_pin_skip_msg}")
  unidyn_pinocchio_skipped(pinocchio_closed_chain "${_unidyn_pin_skip_msg}")
  unidyn_pinocchio_skipped(pinocchio_derivatives "${_unidyn_pin_skip_msg}")
endif()

# ---- URDF import: unidyn's loader against Pinocchio's parser, in two processes ------------------------------
# Pinocchio's URDF parser is compiled (libpinocchio_parsers.so) against the wheel's own urdfdom
# (liburdfdom_model.so.6 and a console_bridge whose soname, libconsole_bridge.so.1.0, is also Debian's);
# unidyn::urdf links Debian's urdfdom (liburdfdom_model.so.3.0). Both in one process would interpose each other's
# symbols. So:
#   pinocchio_urdf_reference  links Pinocchio (and nlohmann_json) only, reads a JSON request (URDF, base, states in
#                             Pinocchio's conventions) and writes Pinocchio's answers as JSON. Compiled with the
#                             default flags, as the wheel's libraries (16-byte Eigen alignment), without sanitizers.
#   test_pinocchio_urdf       links unidyn::urdf (Debian's urdfdom) and never Pinocchio; runs the reference tool via
#                             std::system and compares. Its own environment does not get the wheel's library
#                             directories (they would give Debian's urdfdom the wheel's console_bridge): only the
#                             command it runs does, from UNIDYN_PIN_LIBRARY_PATH. Both processes report the shared
#                             objects they loaded and the test checks that each side has only its own urdfdom.
set(_unidyn_pin_urdf_missing "")
if(NOT (pinocchio_FOUND AND TARGET pinocchio::pinocchio_parsers))
  set(_unidyn_pin_urdf_missing "${_unidyn_pin_skip_msg}")
elseif(NOT TARGET unidyn::urdf)
  set(_unidyn_pin_urdf_missing "SKIPPED: urdfdom not found (unidyn::urdf disabled)")
else()
  find_package(nlohmann_json 3 CONFIG QUIET)
  get_filename_component(_unidyn_pin_prefix "${pinocchio_DIR}/../../.." ABSOLUTE)
  set(_unidyn_pin_robots "${_unidyn_pin_prefix}/share/example-robot-data/robots")
  if(NOT TARGET nlohmann_json::nlohmann_json)
    set(_unidyn_pin_urdf_missing "SKIPPED: nlohmann_json not found (Debian: nlohmann-json3-dev)")
  elseif(NOT EXISTS "${_unidyn_pin_robots}")
    set(_unidyn_pin_urdf_missing
        "SKIPPED: example-robot-data not found in ${_unidyn_pin_prefix} (pip install example-robot-data)")
  endif()
endif()

if(_unidyn_pin_urdf_missing)
  unidyn_pinocchio_skipped(pinocchio_urdf "${_unidyn_pin_urdf_missing}")
else()
  # (pinocchio::pinocchio_parsers' urdfdom::urdf_parser: see cmake/UnidynPinocchio.cmake)
  add_executable(pinocchio_urdf_reference pinocchio_urdf_reference.cpp)
  target_link_libraries(pinocchio_urdf_reference PRIVATE pinocchio::pinocchio_parsers nlohmann_json::nlohmann_json)
  # unidyn_dev_flags' warnings, not its sanitizers: this is the oracle, built like the wheel it links
  target_compile_options(pinocchio_urdf_reference PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${UNIDYN_WERROR}>:-Werror>)

  add_executable(test_pinocchio_urdf test_pinocchio_urdf.cpp)
  target_link_libraries(test_pinocchio_urdf PRIVATE unidyn::urdf nlohmann_json::nlohmann_json unidyn_catch_main
                                                    unidyn_dev_flags)
  target_include_directories(test_pinocchio_urdf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_pinocchio_urdf PRIVATE
    UNIDYN_PIN_REFERENCE="$<TARGET_FILE:pinocchio_urdf_reference>"
    UNIDYN_PIN_PREFIX="${_unidyn_pin_prefix}"
    UNIDYN_PIN_LIBRARY_PATH="${_unidyn_pin_prefix}/lib:${_unidyn_pin_prefix}/lib64"
    UNIDYN_PIN_ROBOTS="${_unidyn_pin_robots}"
    UNIDYN_PIN_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(test_pinocchio_urdf pinocchio_urdf_reference)
  add_test(NAME pinocchio_urdf COMMAND test_pinocchio_urdf)
endif()
