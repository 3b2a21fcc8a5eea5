# An outside project using the installed unidyn package, as its documentation says to:
#   find_package(unidyn 0.1 REQUIRED COMPONENTS urdf cvode)
#   target_link_libraries(app PRIVATE unidyn::unidyn unidyn::urdf unidyn::cvode)
# Built by tests/package/run_consumer.cmake against a fresh install prefix; it can also be configured by
# hand with -DCMAKE_PREFIX_PATH=<unidyn prefix>.
cmake_minimum_required(VERSION 3.16)
project(unidyn_consumer LANGUAGES CXX)

# Optional checks set by the test driver: where the package must come from, and its exact version.
set(UNIDYN_CONSUMER_EXPECTED_PREFIX "" CACHE PATH "If set, unidyn must be found under this prefix")
set(UNIDYN_CONSUMER_EXPECTED_VERSION "" CACHE STRING "If set, the version unidyn must report")

find_package(unidyn 0.1 REQUIRED COMPONENTS urdf cvode)

if(NOT unidyn_urdf_FOUND OR NOT unidyn_cvode_FOUND)
  message(FATAL_ERROR "unidyn components not found: urdf=${unidyn_urdf_FOUND} cvode=${unidyn_cvode_FOUND}")
endif()
foreach(_target unidyn::unidyn unidyn::urdf unidyn::cvode)
  if(NOT TARGET ${_target})
    message(FATAL_ERROR "the unidyn package did not define the target ${_target}")
  endif()
endforeach()
if(NOT UNIDYN_CONSUMER_EXPECTED_PREFIX STREQUAL "")
  get_filename_component(_expected "${UNIDYN_CONSUMER_EXPECTED_PREFIX}" REALPATH)
  get_filename_component(_found "${unidyn_DIR}" REALPATH)
  string(FIND "${_found}/" "${_expected}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "unidyn was found in ${unidyn_DIR}, not under ${UNIDYN_CONSUMER_EXPECTED_PREFIX}")
  endif()
endif()
if(NOT UNIDYN_CONSUMER_EXPECTED_VERSION STREQUAL "" AND NOT unidyn_VERSION VERSION_EQUAL UNIDYN_CONSUMER_EXPECTED_VERSION)
  message(FATAL_ERROR "unidyn reports version ${unidyn_VERSION}, expected ${UNIDYN_CONSUMER_EXPECTED_VERSION}")
endif()
message(STATUS "unidyn ${unidyn_VERSION} from ${unidyn_DIR}")

# Compile unidyn's installed headers as ordinary (non-system) includes, so that -Werror covers them too;
# Eigen, urdfdom and SUNDIALS stay system headers.
if(NOT CMAKE_VERSION VERSION_LESS 3.25)
  set_property(TARGET unidyn::unidyn PROPERTY SYSTEM OFF)
endif()

add_executable(unidyn_consumer main.cpp)
target_link_libraries(unidyn_consumer PRIVATE unidyn::unidyn unidyn::urdf unidyn::cvode)
target_compile_definitions(unidyn_consumer PRIVATE UNIDYN_PACKAGE_VERSION_MAJOR=${unidyn_VERSION_MAJOR}
                                                   UNIDYN_PACKAGE_VERSION_MINOR=${unidyn_VERSION_MINOR})
if(MSVC)
  target_compile_options(unidyn_consumer PRIVATE /W4 /WX)
else()
  target_compile_options(unidyn_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
endif()

# Tell the driver where the executable is, whatever the generator's layout.
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/unidyn_consumer-$<CONFIG>.path" CONTENT "$<TARGET_FILE:unidyn_consumer>")
