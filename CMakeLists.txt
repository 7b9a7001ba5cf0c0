cmake_minimum_required(VERSION 3.25)
project(hil_harness_virtual_device VERSION 0.1.0 LANGUAGES C CXX)

# The host side is C++20; the firmware core is C11 (see firmware-under-test/).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Every executable lands in build/bin/ (DESIGN.md: outputs).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(HIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(HIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
include(scripts/cmake/HilFuzz.cmake)

include(scripts/cmake/HilDependencies.cmake)

enable_testing()

add_subdirectory(proto)
add_subdirectory(motion-rig-sim)
add_subdirectory(virtual-device)
add_subdirectory(firmware-under-test)
add_subdirectory(harness)
add_subdirectory(tests)
