# Tests of the `unidyn` command-line tool (src/): test_cli runs the built binary as a separate process.
#
#   cli                    exit statuses and streams of every error case; `info` on the URDFs in urdf/ (exact values)
#   cli_robot_<name>       `info` on example-robot-data's robots (panda, baxter, talos, ur5), checked against the
#                          URDF as urdfdom reads it; registered only when UNIDYN_PINOCCHIO_PREFIX holds them
#   eval                   `eval`: every error case (status, stream, message), and on models/space_robot_2arms.urdf
#                          the output against the library called in the test process and against invariants
#                          (M symmetric positive definite, M qdd + nle = tau, T = v^T M v / 2, momentum, Jacobians
#                          by finite differences of eval's own placements)
#   eval_scenario          `eval SCENARIO.json`: models/space_robot_2arms_scenario.json on its closed state (keys,
#                          constraint_error ~ 0, closed_chain against the library, the object's Newton-Euler
#                          equation in world axes from the printed numbers, zero-resultant internal wrenches), a
#                          fixed-base variant with gravity, and every scenario error naming its key
#   sim_cli                `sim`: every built-in scenario runs; the held object left alone conserves momentum,
#                          energy and the grasps for 10 s (Adams, rtol 1e-10); the default carries the object along its
#                          path; the CSV grid and header; overrides; a failed run's status, flag and partial CSV;
#                          every scenario error naming its key
#   plot_sim               `sim --plot` draws its PNG (with the venv's matplotlib); without a Python, an error naming it
#   sim_vs_pinocchio       `sim` on a free-floating robot against Pinocchio's ABA integrated by SciPy (1 s, 1e-6);
#                          only with the venv's Python (UNIDYN_PLOT_PYTHON)
#   bench                  `bench`: its JSON rows and table on built-in models (shape, zero allocations per call,
#                          ratios when built with Pinocchio), and every command-line error; times are not checked
#   portable_tool          the installed `unidyn` has no AVX instruction; the benchmark executables have them
#   eval_robot_<name>      the same on example-robot-data's robots (as cli_robot_<name>), and when Pinocchio's
#                          URDF reference tool is built (tests/pinocchio), against Pinocchio too

find_package(nlohmann_json 3 REQUIRED)  # imported targets are per directory: src/'s is not visible here
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE unidyn_catch_main unidyn_dev_flags nlohmann_json::nlohmann_json
                                       urdfdom::urdfdom_model)
target_compile_features(test_cli PRIVATE cxx_std_17)
target_compile_definitions(test_cli PRIVATE UNIDYN_CLI="$<TARGET_FILE:unidyn_cli>"
                                            UNIDYN_CLI_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(test_cli unidyn_cli)  # building the test builds the binary it runs
add_test(NAME cli COMMAND test_cli)

add_executable(test_eval test_eval.cpp)
target_link_libraries(test_eval PRIVATE unidyn::unidyn unidyn::urdf unidyn_catch_main unidyn_dev_flags
                                        nlohmann_json::nlohmann_json)
target_compile_definitions(test_eval PRIVATE UNIDYN_CLI="$<TARGET_FILE:unidyn_cli>"
                                             UNIDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_eval unidyn_cli)
add_test(NAME eval COMMAND test_eval)
set_tests_properties(eval PROPERTIES COST 60)  # (COST: see sim_cli)

add_executable(test_eval_scenario test_eval_scenario.cpp)
target_link_libraries(test_eval_scenario PRIVATE unidyn::unidyn unidyn::urdf unidyn_catch_main unidyn_dev_flags
                                                 nlohmann_json::nlohmann_json)
target_compile_definitions(test_eval_scenario PRIVATE UNIDYN_CLI="$<TARGET_FILE:unidyn_cli>"
                                                      UNIDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_eval_scenario unidyn_cli)
add_test(NAME eval_scenario COMMAND test_eval_scenario)

# `unidyn sim` (built with the cvode component): runs only the binary, so the file is lean
if(TARGET unidyn::cvode)
  add_executable(test_sim_cli test_sim_cli.cpp)
  target_link_libraries(test_sim_cli PRIVATE unidyn_catch_main unidyn_dev_flags nlohmann_json::nlohmann_json)
  target_compile_features(test_sim_cli PRIVATE cxx_std_17)
  target_compile_definitions(test_sim_cli PRIVATE UNIDYN_CLI="$<TARGET_FILE:unidyn_cli>"
                                                  UNIDYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_sim_cli unidyn_cli)
  add_test(NAME sim_cli COMMAND test_sim_cli)
  # COST: ctest -j starts the longest tests first (a fresh build has no timing history; under the sanitizers this one
  # runs three minutes, and last it would run alone)
  set_tests_properties(sim_cli PROPERTIES COST 200)
  # against an independent integration: sim_vs_pinocchio.py runs `unidyn sim` on the free-floating 2-arm space
  # robot (models/space_robot_2arms.urdf, 1 s, Adams at 1e-12) and integrates Pinocchio's ABA with SciPy's
  # solve_ivp from the same state, with the Python that scripts/setup.sh gives pin and scipy (the project's venv)
  if(UNIDYN_PLOT_PYTHON)
    execute_process(COMMAND "${UNIDYN_PLOT_PYTHON}" -c "import pinocchio, scipy" RESULT_VARIABLE _unidyn_sim_py
                    OUTPUT_QUIET ERROR_QUIET)
    if(_unidyn_sim_py EQUAL 0)
      add_test(NAME sim_vs_pinocchio
               COMMAND ${UNIDYN_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sim_vs_pinocchio.py $<TARGET_FILE:unidyn_cli>
                       ${PROJECT_SOURCE_DIR}/models/space_robot_2arms.urdf)
      set_tests_properties(sim_vs_pinocchio PROPERTIES TIMEOUT 120)
    else()
      message(STATUS "unidyn: sim test against Pinocchio disabled (${UNIDYN_PLOT_PYTHON} has no pinocchio or scipy)")
    endif()
  endif()
endif()

# example-robot-data, as shipped in the pin wheel's prefix
set(_unidyn_cli_robots "${UNIDYN_PINOCCHIO_PREFIX}/share/example-robot-data/robots")
set(_unidyn_cli_robot_files
    panda panda_description/urdf/panda.urdf
    baxter baxter_description/urdf/baxter.urdf
    talos talos_data/robots/talos_reduced.urdf
    ur5 ur_description/urdf/ur5_robot.urdf)
set(_unidyn_cli_found "")
set(_unidyn_cli_missing "")
if(UNIDYN_PINOCCHIO_PREFIX)
  while(_unidyn_cli_robot_files)
    list(POP_FRONT _unidyn_cli_robot_files _name _file)
    if(EXISTS "${_unidyn_cli_robots}/${_file}")
      list(APPEND _unidyn_cli_found ${_name})
      add_test(NAME cli_robot_${_name} COMMAND test_cli "[${_name}]")
      add_test(NAME eval_robot_${_name} COMMAND test_eval "[${_name}]")
    else()
      list(APPEND _unidyn_cli_missing ${_file})
    endif()
  endwhile()
endif()
if(_unidyn_cli_found)
  target_compile_definitions(test_cli PRIVATE UNIDYN_CLI_ROBOTS_DIR="${_unidyn_cli_robots}")
  target_compile_definitions(test_eval PRIVATE UNIDYN_CLI_ROBOTS_DIR="${_unidyn_cli_robots}")
  # Pinocchio's answers, from the reference tool of tests/pinocchio (its own process: it links the wheel's
  # urdfdom, this test Debian's); only the command it runs gets the wheel's library directories
  if(TARGET pinocchio_urdf_reference)
    target_compile_definitions(test_eval PRIVATE
      UNIDYN_PIN_REFERENCE="$<TARGET_FILE:pinocchio_urdf_reference>"
      UNIDYN_PIN_LIBRARY_PATH="${UNIDYN_PINOCCHIO_PREFIX}/lib:${UNIDYN_PINOCCHIO_PREFIX}/lib64")
    add_dependencies(test_eval pinocchio_urdf_reference)
    message(STATUS "unidyn: eval tests on example-robot-data also against Pinocchio's URDF reference tool")
  endif()
  list(JOIN _unidyn_cli_found ", " _list)
  message(STATUS "unidyn: CLI tests on example-robot-data: ${_list}")
endif()
if(NOT UNIDYN_PINOCCHIO_PREFIX)
  message(STATUS "unidyn: CLI tests on example-robot-data disabled (UNIDYN_PINOCCHIO_PREFIX is not set)")
elseif(_unidyn_cli_missing)
  list(JOIN _unidyn_cli_missing ", " _list)
  message(STATUS "unidyn: CLI tests on example-robot-data: not found under ${_unidyn_cli_robots}: ${_list}")
endif()

# `unidyn bench` (built when Google Benchmark was found): `unidyn` runs its runner, unidyn-bench, beside it
if(TARGET unidyn_bench_runner)
  add_executable(test_bench test_bench.cpp)
  target_link_libraries(test_bench PRIVATE unidyn_catch_main unidyn_dev_flags nlohmann_json::nlohmann_json)
  target_compile_features(test_bench PRIVATE cxx_std_17)
  target_compile_definitions(test_bench PRIVATE UNIDYN_CLI="$<TARGET_FILE:unidyn_cli>")
  add_dependencies(test_bench unidyn_cli unidyn_bench_runner)
  if(TARGET unidyn::cvode)
    target_compile_definitions(test_bench PRIVATE UNIDYN_TEST_SIM_BENCH=1)  # `unidyn bench --sim` is built
  endif()
  if(TARGET unidyn_bench_pinocchio_urdf)
    target_compile_definitions(test_bench PRIVATE UNIDYN_TEST_PINOCCHIO_URDF=1
                                                  UNIDYN_TEST_PINOCCHIO_URDF_PROGRAM="$<TARGET_FILE:unidyn_bench_pinocchio_urdf>")
  endif()
  add_test(NAME bench COMMAND test_bench)
endif()

# The installed tool runs on any CPU of its architecture: `cmake --install --component tool` into a scratch
# prefix, then objdump -d finds no AVX register (ymm, zmm) in bin/unidyn, and finds them in the benchmark
# executables (unidyn-bench, unidyn_benchmarks), which keep -march=native. Only where that option is on (an
# AVX machine is assumed: on one without, the second half fails and says so) and not under the sanitizers.
find_program(UNIDYN_OBJDUMP objdump)
if(UNIDYN_BENCH_NATIVE AND NOT UNIDYN_SANITIZE AND UNIDYN_OBJDUMP AND TARGET unidyn_bench_runner
   AND TARGET unidyn_benchmarks AND NOT IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}"
   AND NOT IS_ABSOLUTE "${CMAKE_INSTALL_LIBEXECDIR}")
  add_test(NAME portable_tool
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/portable_tool
                   -DTOOL=${CMAKE_INSTALL_BINDIR}/$<TARGET_FILE_NAME:unidyn_cli>
                   -DRUNNER=${CMAKE_INSTALL_LIBEXECDIR}/unidyn/$<TARGET_FILE_NAME:unidyn_bench_runner>
                   -DBENCHMARKS=$<TARGET_FILE:unidyn_benchmarks> -DCONFIG=$<CONFIG> -DOBJDUMP=${UNIDYN_OBJDUMP}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/portable_tool.cmake)
  set_tests_properties(portable_tool PROPERTIES TIMEOUT 300)
endif()

# The Schur-complement plot: scripts/plot-schur.py on the JSON of a short `unidyn bench --schur` run, with the
# Python that scripts/setup.sh gives matplotlib (the project's venv); checks that a PNG comes out
if(TARGET unidyn_bench_suite AND UNIDYN_PLOT_PYTHON)
  execute_process(COMMAND "${UNIDYN_PLOT_PYTHON}" -c "import matplotlib" RESULT_VARIABLE _unidyn_mpl
                  OUTPUT_QUIET ERROR_QUIET)
  if(_unidyn_mpl EQUAL 0)
    add_test(NAME plot_dynamics
             COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:unidyn_cli> -DPYTHON=${UNIDYN_PLOT_PYTHON}
                     -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/plot-dynamics.py
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plot_dynamics -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_dynamics.cmake)
    add_test(NAME plot_schur
             COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:unidyn_cli> -DPYTHON=${UNIDYN_PLOT_PYTHON}
                     -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/plot-schur.py -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plot_schur
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_schur.cmake)
    if(TARGET unidyn::cvode)
      add_test(NAME plot_sim
               COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:unidyn_cli> -DPYTHON=${UNIDYN_PLOT_PYTHON}
                       -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plot_sim -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_sim.cmake)
    endif()
    message(STATUS "unidyn: plot test with ${UNIDYN_PLOT_PYTHON}")
  else()
    message(STATUS "unidyn: plot test disabled (${UNIDYN_PLOT_PYTHON} has no matplotlib)")
  endif()
endif()
