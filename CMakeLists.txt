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
option(SPH_BUILD_RENDERER "Build the Embree renderer (needs Embree, OpenEXR, libpng, tinyobjloader)" ON)
option(SPH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(SPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)
# CI builds with warnings as errors (GCC and Clang); a plain build only prints them.
option(SPH_WERROR "Treat compiler warnings as errors" OFF)
if(SPH_WERROR)
  add_compile_options(-Werror)
endif()
# errno is never read: without this, every sqrt carries a branch to the library call that sets it.
add_compile_options(-fno-math-errno)
# Debug builds keep assert(): their __FILE__ strings name sources relative to the project, so no
# installed binary carries the path of the tree it was built in.
add_compile_options($<$<CONFIG:Debug>:-fmacro-prefix-map=${CMAKE_CURRENT_SOURCE_DIR}/=>)

# Where the tests find the bundled scenes and the paper's data (tests only: the shipped tools find
# their data beside the executable, see tools/datadir).
set(SPH_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

include(GNUInstallDirs)
# The tools' data folder relative to their bin folder, the same in the build tree and the install.
set(SPH_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/spheresample)
file(RELATIVE_PATH SPH_DATA_FROM_BINDIR ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SPH_DATA_INSTALL_DIR})
# Interpreter for the plot scripts (overridable at run time with SPH_PYTHON): the first python3 on
# PATH that imports matplotlib, then the system one (a pyenv or venv python3 first on PATH often lacks it).
set(SPH_CONFIGURED_PYTHON "" CACHE FILEPATH "python3 with matplotlib for the plots")
if(NOT SPH_CONFIGURED_PYTHON)
  string(REPLACE ":" ";" _sph_path "$ENV{PATH}")
  foreach(_dir IN LISTS _sph_path ITEMS /usr/bin)
    if(EXISTS "${_dir}/python3")
      execute_process(COMMAND "${_dir}/python3" -c "import matplotlib" RESULT_VARIABLE _sph_rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(_sph_rc EQUAL 0)
        set(SPH_CONFIGURED_PYTHON "${_dir}/python3" CACHE FILEPATH "python3 with matplotlib for the plots" FORCE)
        break()
      endif()
    endif()
  endforeach()
  if(NOT SPH_CONFIGURED_PYTHON)
    message(STATUS "No python3 with matplotlib found: plots need SPH_PYTHON at run time")
  endif()
endif()

enable_testing()
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
find_package(CLI11 QUIET)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)

# Libraries from the bottom layer up, then the tools, tests and benchmarks.
add_subdirectory(samplers)
add_subdirectory(discrepancy)
include(discrepancy/worst_case.cmake)
add_subdirectory(common)
add_subdirectory(image)
if(SPH_BUILD_RENDERER)
  add_subdirectory(renderer)
endif()
add_subdirectory(mpi)  # distributed runs (MPI if found)
add_subdirectory(tools)
add_subdirectory(tests)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
# libFuzzer targets for the scene and OBJ parsers: clang only, built by fuzz/run.sh.
if(SPH_FUZZ)
  add_subdirectory(fuzz)
endif()

include(cmake/install.cmake)
