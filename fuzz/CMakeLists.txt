# libFuzzer targets for the scene JSON parser, the OBJ/MTL loader, the pbrt-v4, PLY and Mitsuba 3 readers and image textures (built with -DSPH_FUZZ=ON and
# clang; fuzz/run.sh configures build-fuzz and runs them for a bounded time).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "-DCMAKE_C_COMPILER=clang, or use fuzz/run.sh")
endif()
if(NOT TARGET sph_renderer)
  message(FATAL_ERROR "SPH_FUZZ needs the renderer (SPH_BUILD_RENDERER=ON)")
endif()
# Coverage instrumentation + ASan/UBSan for the code under test; UB aborts so libFuzzer sees it.
set(_sph_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
foreach(_t sph_samplers sph_renderer)
  target_compile_options(${_t} PRIVATE ${_sph_fuzz_flags})
endforeach()
foreach(_t fuzz_scene_json fuzz_obj fuzz_pbrt fuzz_ply fuzz_mitsuba fuzz_texture)
  add_executable(${_t} ${_t}.cpp)
  target_link_libraries(${_t} PRIVATE sph_renderer)
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${_t} PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
  target_compile_options(${_t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                         -fno-omit-frame-pointer)
  target_link_options(${_t} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
