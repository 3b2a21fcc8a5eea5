# The installed package, consumed the way an outside project would: install into a fresh prefix inside
# the build tree, then configure, build and run tests/package/consumer against that prefix only.
#
#   package_install         cmake --install <build dir> --prefix <this dir>/prefix   (fixture set-up)
#   package_consumer        configure + build + run the consumer (find_package(unidyn 0.1 ... urdf cvode))
#   package_version_reject  find_package(unidyn 0.2 / 1.0 / 0.1.1) must reject the installed 0.1.0
#
# Both consumers share the one install through the `unidyn_package` fixture, so `ctest -j` cannot race
# on the prefix and `ctest -R package_consumer` still runs the install first.

# An absolute install directory would escape `--prefix` and write outside the build tree.
foreach(_dir CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
  if(IS_ABSOLUTE "${${_dir}}")
    message(STATUS "unidyn: ${_dir} is absolute (${${_dir}}); package tests disabled")
    return()
  endif()
endforeach()

get_property(_unidyn_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(_unidyn_multi_config)
  set(_unidyn_multi_config ON)
else()
  set(_unidyn_multi_config OFF)
endif()

set(_unidyn_package_args
    "-DUNIDYN_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "-DUNIDYN_VERSION=${PROJECT_VERSION}"
    "-DPACKAGE_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}"
    "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}"
    "-DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix"
    "-DINSTALL_INCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}"
    "-DINSTALL_LIBDIR=${CMAKE_INSTALL_LIBDIR}"
    "-DCONFIG=$<CONFIG>"
    "-DMULTI_CONFIG=${_unidyn_multi_config}"
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DGENERATOR_PLATFORM=${CMAKE_GENERATOR_PLATFORM}"
    "-DGENERATOR_TOOLSET=${CMAKE_GENERATOR_TOOLSET}"
    "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}")
set(_unidyn_run_consumer ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)

add_test(NAME package_install COMMAND ${CMAKE_COMMAND} -DSTEP=install ${_unidyn_package_args} -P ${_unidyn_run_consumer})
add_test(NAME package_consumer COMMAND ${CMAKE_COMMAND} -DSTEP=consume ${_unidyn_package_args} -P ${_unidyn_run_consumer})
add_test(NAME package_version_reject COMMAND ${CMAKE_COMMAND} -DSTEP=reject ${_unidyn_package_args} -P ${_unidyn_run_consumer})

set_tests_properties(package_install PROPERTIES FIXTURES_SETUP unidyn_package LABELS package TIMEOUT 300)
set_tests_properties(package_consumer package_version_reject PROPERTIES FIXTURES_REQUIRED unidyn_package
                                                                        LABELS package TIMEOUT 900)
# started early under ctest -j (about a minute: it configures and builds a project)
set_tests_properties(package_consumer PROPERTIES COST 70)

# The consumer needs both components; without their dependencies it is skipped, visibly.
if(NOT TARGET unidyn_urdf OR NOT TARGET unidyn_cvode)
  message(STATUS "unidyn: components urdf and cvode are not both available; test package_consumer disabled")
  set_tests_properties(package_consumer PROPERTIES DISABLED TRUE)
endif()
