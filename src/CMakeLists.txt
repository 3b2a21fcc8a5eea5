# The `unidyn` command-line tool (subcommands: info, eval, bench; later sim).
find_package(nlohmann_json 3 REQUIRED)
# main.cpp dispatches; each subcommand is one file exporting a cli::Subcommand (cli.hpp)
add_executable(unidyn_cli main.cpp info.cpp eval.cpp bench.cpp)
set_target_properties(unidyn_cli PROPERTIES OUTPUT_NAME unidyn)
target_link_libraries(unidyn_cli PRIVATE unidyn::unidyn unidyn::urdf nlohmann_json::nlohmann_json unidyn_dev_flags)
install(TARGETS unidyn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `unidyn bench` runs the benchmark suite (bench/): linking it also gives every file of the tool the suite's
# -O3 -march=native, so that one program never mixes Eigen alignments
if(TARGET unidyn_bench_suite)
  target_link_libraries(unidyn_cli PRIVATE unidyn_bench_suite)
  target_compile_definitions(unidyn_cli PRIVATE UNIDYN_HAVE_BENCH)
endif()
