# The `unidyn` command-line tool (subcommands: info, eval, bench, sim), and the benchmark runner that
# `unidyn bench` runs.
#
# Flags: `unidyn` gets the build type's flags only (no -march=native): it runs on any CPU of its architecture.
# The runner `unidyn-bench` links the benchmark suite (bench/) and so gets its -O3 -march=native
# (UNIDYN_BENCH_NATIVE): a benchmark measures the CPU it runs on. It is installed in libexec/unidyn/, where
# `unidyn bench` finds it (or beside `unidyn`, as in the build tree).
find_package(nlohmann_json 3 REQUIRED)
# main.cpp dispatches; each subcommand is one file exporting a cli::Subcommand (cli.hpp); state.cpp (the strict
# state-file reader), scenario.cpp (the scenario-file reader) and json_out.cpp (the JSON writer) serve eval and,
# later, sim
add_executable(unidyn_cli main.cpp info.cpp eval.cpp state.cpp scenario.cpp json_out.cpp bench.cpp)
set_target_properties(unidyn_cli PROPERTIES OUTPUT_NAME unidyn)
target_link_libraries(unidyn_cli PRIVATE unidyn::unidyn unidyn::urdf nlohmann_json::nlohmann_json unidyn_dev_flags)
install(TARGETS unidyn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tool)

# `unidyn sim` (sim.cpp; what it simulates and how it judges the run in sim_case.cpp, the built-in scenarios in
# sim_builtin.cpp) needs the cvode component; its plot is drawn by
# scripts/plot-sim.py, installed in share/unidyn/ and found there relative to the binary (or in the source tree)
if(TARGET unidyn::cvode)
  target_sources(unidyn_cli PRIVATE sim.cpp sim_case.cpp sim_builtin.cpp)
  target_link_libraries(unidyn_cli PRIVATE unidyn::cvode)
  file(RELATIVE_PATH _unidyn_share_from_bin "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/unidyn")
  target_compile_definitions(unidyn_cli PRIVATE UNIDYN_WITH_SIM=1
                                                UNIDYN_PLOT_SCRIPT_SOURCE="${PROJECT_SOURCE_DIR}/scripts/plot-sim.py"
                                                UNIDYN_PLOT_SCRIPT_FROM_BIN="${_unidyn_share_from_bin}"
                                                UNIDYN_PLOT_PYTHON_DEFAULT="python3")
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot-sim.py DESTINATION ${CMAKE_INSTALL_DATADIR}/unidyn COMPONENT tool)
  # `unidyn bench --sim` (bench_sim.cpp) times simulations in this process, with this build's flags: what
  # `unidyn sim` costs, not what the -march=native runner would; not where the benchmarks are off (the sanitizer build)
  if(UNIDYN_BUILD_BENCHMARKS)
    find_package(benchmark QUIET)
  endif()
  if(UNIDYN_BUILD_BENCHMARKS AND TARGET benchmark::benchmark)
    target_sources(unidyn_cli PRIVATE bench_sim.cpp)
    target_link_libraries(unidyn_cli PRIVATE benchmark::benchmark)
    target_compile_definitions(unidyn_cli PRIVATE UNIDYN_WITH_SIM_BENCH=1)
  endif()
endif()

if(TARGET unidyn_bench_suite)
  add_executable(unidyn_bench_runner bench_runner.cpp)
  set_target_properties(unidyn_bench_runner PROPERTIES OUTPUT_NAME unidyn-bench)
  target_link_libraries(unidyn_bench_runner PRIVATE unidyn_bench_suite unidyn::urdf unidyn_dev_flags)
  target_compile_definitions(unidyn_bench_runner PRIVATE UNIDYN_VERSION="${PROJECT_VERSION}")
  set(UNIDYN_BENCH_RUNNER_DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/unidyn)
  install(TARGETS unidyn_bench_runner RUNTIME DESTINATION ${UNIDYN_BENCH_RUNNER_DESTINATION} COMPONENT tool)
  if(TARGET unidyn_bench_pinocchio_urdf)
    # beside the runner, which looks there first (bench/pinocchio_urdf_client.cpp); it links the pin wheel's
    # libraries, so the install keeps their absolute directory on its run path
    set_target_properties(unidyn_bench_pinocchio_urdf PROPERTIES
                          INSTALL_RPATH "${UNIDYN_PINOCCHIO_ROOT}/lib;${UNIDYN_PINOCCHIO_ROOT}/lib64")
    install(TARGETS unidyn_bench_pinocchio_urdf RUNTIME DESTINATION ${UNIDYN_BENCH_RUNNER_DESTINATION} COMPONENT tool)
  endif()
  # `unidyn bench` looks beside itself, then here (relative to its own directory, so the install is relocatable)
  file(RELATIVE_PATH _unidyn_runner_from_bin "${CMAKE_INSTALL_FULL_BINDIR}"
       "${CMAKE_INSTALL_FULL_LIBEXECDIR}/unidyn")
  target_compile_definitions(unidyn_cli PRIVATE UNIDYN_BENCH_RUNNER="$<TARGET_FILE_NAME:unidyn_bench_runner>"
                                                UNIDYN_BENCH_RUNNER_FROM_BIN="${_unidyn_runner_from_bin}")
endif()
