# fuzz_urdf: libFuzzer target for the URDF loader. Only with -DUNIDYN_FUZZ=ON and clang, in a build directory of
# its own (scripts/fuzz-urdf.sh: build-fuzz/); never part of the normal (GCC) build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UNIDYN_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT TARGET unidyn::urdf)
  message(FATAL_ERROR "UNIDYN_FUZZ needs the urdf component (urdfdom not found)")
endif()

add_executable(fuzz_urdf fuzz_urdf.cpp)
target_link_libraries(fuzz_urdf PRIVATE unidyn::urdf)
# Eigen's and unidyn's assertions stay on (no NDEBUG); -O1 -g for fast but readable sanitizer reports.
target_compile_options(fuzz_urdf PRIVATE -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
                                         -fno-sanitize-recover=all)
target_link_options(fuzz_urdf PRIVATE -fsanitize=fuzzer,address,undefined)
