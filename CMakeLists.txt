cmake_minimum_required(VERSION 3.22)
project(spheresample VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# Every executable lands in build/bin so the README commands are stable.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SPH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SPH_BUILD_RENDERER "Build the Embree renderer (needs Embree, OIIO, tinyobjloader)" ON)
option(SPH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(SPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)
# errno is never read: without this, every sqrt carries a branch to the library call that sets it.
add_compile_options(-fno-math-errno)

# Where the tests find the bundled scenes and the paper's data.
set(SPH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

enable_testing()
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
find_package(CLI11 QUIET)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)

add_subdirectory(samplers)
include(discrepancy/worst_case.cmake)
if(SPH_BUILD_RENDERER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/renderer/CMakeLists.txt)
  add_subdirectory(renderer)
endif()
# tools/, tests/ and bench/ pick up every sub-folder that has a CMakeLists.txt.
add_subdirectory(tools)
add_subdirectory(tests)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
# libFuzzer targets for the scene and OBJ parsers: clang only, built by fuzz/run.sh.
if(SPH_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
