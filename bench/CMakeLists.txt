# Benchmarks: Google Benchmark (Debian: libbenchmark-dev), unidyn side by side with Pinocchio when the top level
# found it (UNIDYN_PINOCCHIO_PREFIX). The suite is a static library used by `unidyn_benchmarks` (here) and by
# `unidyn-bench`, the runner that `unidyn bench` starts (src/).
#
# Flags: -O3 -march=native (UNIDYN_BENCH_NATIVE) for the suite, both libraries' algorithms alike (Pinocchio is used
# header-only, so its algorithms compile with the same flags), and for every executable that links the suite: one
# program must not mix translation units built for different vector widths (Eigen's alignment would differ). Only
# benchmark executables link it; the `unidyn` tool and the library targets never get -march=native.
find_package(benchmark QUIET)
find_package(nlohmann_json 3 QUIET)
if(NOT TARGET benchmark::benchmark OR NOT TARGET nlohmann_json::nlohmann_json)
  message(STATUS "unidyn: Google Benchmark or nlohmann_json not found: benchmarks and `unidyn bench` disabled")
  return()
endif()

set(UNIDYN_BENCH_COMPILE_OPTIONS "")
if(UNIDYN_BENCH_NATIVE AND NOT UNIDYN_SANITIZE)
  # GCC 12 at -O3 -march=native reports false positives that depend on the CPU it builds on: its own AVX-512
  # intrinsics (_mm512_undefined_* in avx512fintrin.h) as maybe-uninitialized, and Eigen's wide loads of 3- and
  # 6-vectors as out of bounds (-Warray-bounds, -Wstringop-overread/-overflow; on AVX2 in joint.hpp, urdf.hpp,
  # space_robot.hpp, exp_log.hpp, and on AVX-512 elsewhere). The same code is compiled with these warnings as
  # errors in the tests' builds (-O2 and the sanitizer build, no -march=native), so they stay checked there.
  set(UNIDYN_BENCH_COMPILE_OPTIONS -O3 -march=native -Wno-maybe-uninitialized -Wno-array-bounds
                                   -Wno-stringop-overread -Wno-stringop-overflow)
endif()
set(UNIDYN_BENCH_COMPILE_OPTIONS "${UNIDYN_BENCH_COMPILE_OPTIONS}" PARENT_SCOPE)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _unidyn_bt)
string(JOIN " " _unidyn_bench_flags ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_unidyn_bt}} ${UNIDYN_BENCH_COMPILE_OPTIONS})

set(_unidyn_bench_sources suite.cpp models.cpp closed_chain.cpp alloc_counter.cpp pinocchio_urdf_client.cpp)
add_library(unidyn_bench_suite STATIC ${_unidyn_bench_sources})
target_include_directories(unidyn_bench_suite PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(unidyn_bench_suite PUBLIC unidyn::unidyn benchmark::benchmark
                                         PRIVATE unidyn::urdf nlohmann_json::nlohmann_json unidyn_dev_flags)
target_compile_options(unidyn_bench_suite PUBLIC ${UNIDYN_BENCH_COMPILE_OPTIONS})
target_compile_definitions(unidyn_bench_suite PRIVATE UNIDYN_BENCH_FLAGS="${_unidyn_bench_flags}")
if(NOT UNIDYN_SANITIZE)
  # the sanitizers replace malloc themselves; elsewhere the suite counts allocations at malloc
  target_compile_definitions(unidyn_bench_suite PRIVATE UNIDYN_BENCH_COUNT_ALLOCATIONS)
endif()

# Pinocchio's side in its own translation unit: its include directory also holds the wheel's console_bridge,
# which models.cpp (Debian's urdfdom) must not see
if(UNIDYN_PINOCCHIO_FOUND)
  add_library(unidyn_bench_pinocchio OBJECT pinocchio.cpp)
  # support/pinocchio/mirror.hpp: the Pinocchio model of ours, shared with the cross-checks (tests/pinocchio)
  target_include_directories(unidyn_bench_pinocchio PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(unidyn_bench_pinocchio PRIVATE unidyn::unidyn benchmark::benchmark
                                               pinocchio::pinocchio_headers unidyn_dev_flags)
  target_compile_options(unidyn_bench_pinocchio PRIVATE ${UNIDYN_BENCH_COMPILE_OPTIONS})
  target_sources(unidyn_bench_suite PRIVATE $<TARGET_OBJECTS:unidyn_bench_pinocchio>)
  set(_unidyn_robots "${UNIDYN_PINOCCHIO_ROOT}/share/example-robot-data/robots")
  if(EXISTS "${_unidyn_robots}")
    target_compile_definitions(unidyn_bench_suite PRIVATE UNIDYN_BENCH_ROBOTS_DIR="${_unidyn_robots}")
  endif()
else()
  target_sources(unidyn_bench_suite PRIVATE no_pinocchio.cpp)
endif()

# Pinocchio loaded by its own URDF parser, as its users load it: a program of its own (pinocchio_urdf.cpp), which
# the suite runs (pinocchio_urdf_client.cpp). It links the compiled parser and so the wheel's urdfdom, which must
# not share a process with unidyn::urdf's (Debian's). Same flags as the suite; the Model comes from the wheel's
# 16-byte-aligned library, so Eigen is held to that alignment here (PINOCCHIO.md in the project's notes: otherwise
# ~Model frees with the wrong alignment).
if(UNIDYN_PINOCCHIO_FOUND AND TARGET pinocchio::pinocchio_parsers AND NOT UNIDYN_SANITIZE)
  add_executable(unidyn_bench_pinocchio_urdf pinocchio_urdf.cpp)
  target_link_libraries(unidyn_bench_pinocchio_urdf PRIVATE pinocchio::pinocchio_parsers benchmark::benchmark
                                                            nlohmann_json::nlohmann_json)
  target_compile_options(unidyn_bench_pinocchio_urdf PRIVATE ${UNIDYN_BENCH_COMPILE_OPTIONS} -Wall -Wextra -Wpedantic
                                                             $<$<BOOL:${UNIDYN_WERROR}>:-Werror>)
  target_compile_definitions(unidyn_bench_pinocchio_urdf PRIVATE EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1
                                                                 UNIDYN_BENCH_FLAGS="${_unidyn_bench_flags}")
  target_compile_definitions(unidyn_bench_suite PRIVATE
    UNIDYN_BENCH_PINOCCHIO_URDF="$<TARGET_FILE:unidyn_bench_pinocchio_urdf>"
    UNIDYN_BENCH_PINOCCHIO_LIBRARY_PATH="${UNIDYN_PINOCCHIO_ROOT}/lib:${UNIDYN_PINOCCHIO_ROOT}/lib64")
  add_dependencies(unidyn_bench_suite unidyn_bench_pinocchio_urdf)
endif()

add_executable(unidyn_benchmarks main.cpp)
target_link_libraries(unidyn_benchmarks PRIVATE unidyn_bench_suite unidyn_dev_flags)

# the forward dynamics' derivatives, unidyn's AD against Pinocchio's computeABADerivatives (derivatives.cpp): off by
# default, because the 32-wide AD instantiation of aba at -O3 and Pinocchio's derivatives are minutes of compile
# time that the suite and CI need not pay (tests/pinocchio/test_pinocchio_derivatives.cpp checks the same results)
option(UNIDYN_BENCH_DERIVATIVES "Build unidyn_bench_derivatives (AD derivatives against computeABADerivatives)" OFF)
if(UNIDYN_BENCH_DERIVATIVES AND UNIDYN_PINOCCHIO_FOUND)
  # Pinocchio's headers through an object library, as for the suite: linked to the program they would put the
  # wheel's library directory (its console_bridge) on the run path of a program that links Debian's urdfdom
  add_library(unidyn_bench_derivatives_objects OBJECT derivatives.cpp)
  target_include_directories(unidyn_bench_derivatives_objects PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(unidyn_bench_derivatives_objects PRIVATE unidyn::unidyn benchmark::benchmark
                                                                 pinocchio::pinocchio_headers unidyn_dev_flags)
  target_compile_options(unidyn_bench_derivatives_objects PRIVATE ${UNIDYN_BENCH_COMPILE_OPTIONS})
  add_executable(unidyn_bench_derivatives $<TARGET_OBJECTS:unidyn_bench_derivatives_objects>)
  target_link_libraries(unidyn_bench_derivatives PRIVATE unidyn_bench_suite unidyn_dev_flags)
elseif(UNIDYN_BENCH_DERIVATIVES)
  message(WARNING "unidyn: UNIDYN_BENCH_DERIVATIVES needs Pinocchio (UNIDYN_PINOCCHIO_PREFIX); not built")
endif()
