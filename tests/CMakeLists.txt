find_package(Catch2 2 REQUIRED)

add_library(unidyn_catch_main OBJECT support/catch_main.cpp)
target_link_libraries(unidyn_catch_main PUBLIC Catch2::Catch2)

# unidyn_test(NAME source...): one Catch2 executable per topic, registered with ctest.
function(unidyn_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE unidyn::unidyn unidyn_catch_main unidyn_dev_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
endfunction()

unidyn_test(test_spatial test_spatial.cpp)
unidyn_test(test_builder test_builder.cpp)
unidyn_test(test_configuration test_configuration.cpp)
unidyn_test(test_kinematics test_kinematics.cpp)
unidyn_test(test_reference test_reference.cpp)
unidyn_test(test_dynamics test_dynamics.cpp)
unidyn_test(test_ltdl test_ltdl.cpp)
unidyn_test(test_reduced test_reduced.cpp)
unidyn_test(test_cooperative test_cooperative.cpp)
unidyn_test(test_cooperative_inverse test_cooperative_inverse.cpp)
# many states per call (algorithm/batch.hpp): the Packet4 scalar through ABA, RNEA and CRBA
unidyn_test(test_batch test_batch.cpp)
# the scalar template: long double, AutoDiffScalar, Model::cast, the AD derivatives of the forward dynamics
# (test_scalar); the cooperative algorithms in the same scalars (test_scalar_cooperative), apart so that the build's
# two dearest files (about 4 CPU-minutes and 4 GB each at -O2) compile in parallel. Not in the sanitizer build (CI
# time): they instantiate every algorithm twice more and 32-wide AD scalars run slowly unoptimised; the same
# templates run there in double through every other test
if(NOT UNIDYN_SANITIZE)
  unidyn_test(test_scalar test_scalar.cpp)
  unidyn_test(test_scalar_cooperative test_scalar_cooperative.cpp)
endif()
# counts every global operator new: its own executable, no Catch2 main shared with others
unidyn_test(test_allocation test_allocation.cpp)

# URDF import (component urdf)
if(TARGET unidyn::urdf)
  unidyn_test(test_urdf test_urdf.cpp)
  target_link_libraries(test_urdf PRIVATE unidyn::urdf)
  target_compile_definitions(test_urdf PRIVATE UNIDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  unidyn_test(test_urdf_regressions test_urdf_regressions.cpp)
  target_link_libraries(test_urdf_regressions PRIVATE unidyn::urdf)
  # URDF export: round trips through the loader; the space robot family and its committed models/*.urdf
  unidyn_test(test_urdf_writer test_urdf_writer.cpp)
  target_link_libraries(test_urdf_writer PRIVATE unidyn::urdf)
  unidyn_test(test_space_robot test_space_robot.cpp)
  target_link_libraries(test_space_robot PRIVATE unidyn::urdf)
  target_compile_definitions(test_space_robot PRIVATE UNIDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# the simulator core (include/unidyn/sim/: RK4 and CVODE; component cvode)
if(TARGET unidyn::cvode)
  unidyn_test(test_sim test_sim.cpp)
  target_link_libraries(test_sim PRIVATE unidyn::cvode)
endif()

# ctest -j starts the longest first (COST; a fresh build has no timing history): these run 20–45 s under the
# sanitizers
set_tests_properties(test_kinematics test_dynamics PROPERTIES COST 40)
set_tests_properties(test_reduced test_cooperative_inverse PROPERTIES COST 20)

# the installed package, consumed by an external project
add_subdirectory(package)
# cross-checks against Pinocchio (skipped, visibly, when it is not found)
add_subdirectory(pinocchio)

# ---- the `unidyn` command-line tool (src/): tests/cli -----------------------------------------------------
if(TARGET unidyn_cli)
  add_subdirectory(cli)
endif()
