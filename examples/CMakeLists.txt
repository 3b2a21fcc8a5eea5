add_executable(dual_arm_kinematics dual_arm_kinematics.cpp)
target_link_libraries(dual_arm_kinematics PRIVATE unidyn::unidyn unidyn_dev_flags)
# writes models/space_robot_*.urdf (generated files; see models/README.md)
add_executable(make_space_robot_urdfs make_space_robot_urdfs.cpp)
target_link_libraries(make_space_robot_urdfs PRIVATE unidyn::unidyn unidyn_dev_flags)

# The tutorial examples of the paper's section 8 and Appendix C: each simulates one case with CVODE (component
# cvode), checks what it is about and exits non-zero if that fails, so each is also a smoke test (example_<name>).
if(TARGET unidyn::cvode)
  set(_unidyn_sim_examples fixed_base_arm free_floating_dual_arm free_flying_thrusters flexible_base flexible_arm
                           underactuated_arm)
  # this directory is added before the top level's enable_testing(); enable it here so that add_test counts
  if(UNIDYN_BUILD_TESTS)
    enable_testing()
  endif()
  foreach(name IN LISTS _unidyn_sim_examples)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE unidyn::unidyn unidyn::cvode unidyn_dev_flags)
    if(UNIDYN_BUILD_TESTS)
      add_test(NAME example_${name} COMMAND ${name})
    endif()
  endforeach()
else()
  message(STATUS "unidyn: SUNDIALS 6 not found, the simulation examples are not built")
endif()
