# HIL_FUZZ: the libFuzzer build of tests/fuzz/ (docs/testing.md, "Fuzzing"). Clang only: libFuzzer
# ships with clang (Debian: clang and libclang-rt-14-dev; scripts/fuzz.sh configures it). Every target
# is compiled with the fuzzer's coverage instrumentation and ASan/UBSan, so that the parsers' callees
# in the libraries are instrumented too; only the fuzz executables link libFuzzer's main.
option(HIL_FUZZ "Build the libFuzzer targets of tests/fuzz with ASan and UBSan (clang only)" OFF)
set(HIL_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz.<name> test fuzzes (-max_total_time)")

if(HIL_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR
      "HIL_FUZZ=ON needs clang for C and C++ (libFuzzer is part of clang), but the compilers are "
      "${CMAKE_C_COMPILER_ID} (${CMAKE_C_COMPILER}) and ${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). "
      "Configure a fresh build folder with CC=clang CXX=clang++ (scripts/fuzz.sh does; "
      "scripts/bootstrap.sh --with-fuzz installs clang and libclang-rt-14-dev).")
  endif()
  if(HIL_SANITIZE)
    message(FATAL_ERROR "HIL_FUZZ=ON already builds with ASan and UBSan: leave HIL_SANITIZE off")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
