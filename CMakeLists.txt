cmake_minimum_required(VERSION 3.16)
project(unidyn VERSION 0.1.0 DESCRIPTION "Unified dynamics of robot manipulator systems" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(UNIDYN_IS_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(UNIDYN_IS_TOP_LEVEL ON)
endif()
option(UNIDYN_BUILD_TESTS "Build the tests" ${UNIDYN_IS_TOP_LEVEL})
option(UNIDYN_BUILD_EXAMPLES "Build the examples" ${UNIDYN_IS_TOP_LEVEL})
option(UNIDYN_WERROR "Treat warnings as errors in unidyn's own targets" OFF)
option(UNIDYN_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(UNIDYN_PINOCCHIO_PREFIX "" CACHE PATH "Prefix of a Pinocchio install (e.g. the pin wheel's cmeel.prefix) for cross-checks")
set(UNIDYN_PLOT_PYTHON "" CACHE FILEPATH "A Python with matplotlib, for the plot test (scripts/plot-schur.py); empty: no plot test")

# ---- the core library: header-only, Eigen only ---------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(unidyn INTERFACE)
add_library(unidyn::unidyn ALIAS unidyn)
target_include_directories(unidyn INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(unidyn INTERFACE cxx_std_17)
target_link_libraries(unidyn INTERFACE Eigen3::Eigen)

# ---- components: further INTERFACE targets carrying their dependency ---------------------------------
set(UNIDYN_COMPONENTS "")
find_package(urdfdom QUIET)
if(TARGET urdfdom::urdfdom_model)
  add_library(unidyn_urdf INTERFACE)
  add_library(unidyn::urdf ALIAS unidyn_urdf)
  set_target_properties(unidyn_urdf PROPERTIES EXPORT_NAME urdf)
  target_link_libraries(unidyn_urdf INTERFACE unidyn urdfdom::urdfdom_model)
  list(APPEND UNIDYN_COMPONENTS urdf)
else()
  message(STATUS "unidyn: urdfdom not found, component 'urdf' disabled")
endif()
find_package(SUNDIALS 6 QUIET)
if(TARGET SUNDIALS::cvode_shared)
  add_library(unidyn_cvode INTERFACE)
  add_library(unidyn::cvode ALIAS unidyn_cvode)
  set_target_properties(unidyn_cvode PROPERTIES EXPORT_NAME cvode)
  target_link_libraries(unidyn_cvode INTERFACE unidyn SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                                               SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
  list(APPEND UNIDYN_COMPONENTS cvode)
else()
  message(STATUS "unidyn: SUNDIALS 6 not found, component 'cvode' disabled")
endif()

# ---- install and package -------------------------------------------------------------------------------
set(UNIDYN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/unidyn)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS unidyn EXPORT unidynTargets)
install(EXPORT unidynTargets NAMESPACE unidyn:: DESTINATION ${UNIDYN_CMAKE_DIR})
foreach(comp IN LISTS UNIDYN_COMPONENTS)
  install(TARGETS unidyn_${comp} EXPORT unidyn-${comp}Targets)
  install(EXPORT unidyn-${comp}Targets NAMESPACE unidyn:: DESTINATION ${UNIDYN_CMAKE_DIR})
endforeach()
configure_package_config_file(cmake/unidynConfig.cmake.in ${PROJECT_BINARY_DIR}/unidynConfig.cmake
                              INSTALL_DESTINATION ${UNIDYN_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/unidynConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/unidynConfig.cmake ${PROJECT_BINARY_DIR}/unidynConfigVersion.cmake
        DESTINATION ${UNIDYN_CMAKE_DIR})

# ---- our own executables: warnings (as errors with UNIDYN_WERROR), sanitizers ------------------------
add_library(unidyn_dev_flags INTERFACE)
target_compile_options(unidyn_dev_flags INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${UNIDYN_WERROR}>:-Werror>)
if(UNIDYN_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings inside Eigen under ASan
  target_compile_options(unidyn_dev_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                                                    -fno-omit-frame-pointer -Wno-maybe-uninitialized)
  target_link_options(unidyn_dev_flags INTERFACE -fsanitize=address,undefined)
endif()

# Pinocchio (optional): the cross-checks and the side-by-side benchmarks; the library never depends on it
if(UNIDYN_IS_TOP_LEVEL)
  include(cmake/UnidynPinocchio.cmake)
endif()

# the benchmark suite (Google Benchmark): unidyn_benchmarks (bench/) and the runner of `unidyn bench` (src/); not
# in a sanitizer build by default (it times code, it does not test it)
set(_unidyn_bench_default ${UNIDYN_IS_TOP_LEVEL})
if(UNIDYN_SANITIZE)
  set(_unidyn_bench_default OFF)
endif()
option(UNIDYN_BUILD_BENCHMARKS "Build the benchmarks and the runner of `unidyn bench` (needs Google Benchmark)"
       ${_unidyn_bench_default})
option(UNIDYN_BENCH_NATIVE "Compile the benchmarks (unidyn_benchmarks, unidyn-bench) with -O3 -march=native" ON)
if(UNIDYN_BUILD_BENCHMARKS AND TARGET unidyn::urdf)
  add_subdirectory(bench)
endif()

option(UNIDYN_BUILD_TOOLS "Build the unidyn command-line tool" ${UNIDYN_IS_TOP_LEVEL})
if(UNIDYN_BUILD_TOOLS AND TARGET unidyn::urdf)
  add_subdirectory(src)
endif()
if(UNIDYN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(UNIDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- fuzzing: libFuzzer targets (clang only, separate configure; see scripts/fuzz-urdf.sh) --------------
option(UNIDYN_FUZZ "Build the libFuzzer target fuzz_urdf (needs clang and urdfdom)" OFF)
if(UNIDYN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
