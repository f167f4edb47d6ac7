# The fade study: its statistics, an end-to-end run, the CLI (and render's --path-seed error).
include(GoogleTest)
add_executable(test_fade_stats test_fade_stats.cpp)
target_link_libraries(test_fade_stats PRIVATE sph_fade_stats GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_fade_stats DISCOVERY_TIMEOUT 60)

if(NOT TARGET sph_fade)
  return()
endif()
add_executable(test_fade test_fade_run.cpp)
target_link_libraries(test_fade PRIVATE sph_fade GTest::gtest GTest::gtest_main)
target_compile_definitions(test_fade PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
gtest_discover_tests(test_fade DISCOVERY_TIMEOUT 60)

function(fade_cli name exe rc regex)
  add_test(NAME fade_cli.${name}
           COMMAND ${CMAKE_COMMAND} -DEXE=${exe} "-DARGS=${ARGN}" -DRC=${rc} "-DREGEX=${regex}"
                   -P ${CMAKE_SOURCE_DIR}/tests/common/run_cli.cmake)
endfunction()
set(_fade $<TARGET_FILE:fade>)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/cli-out)
fade_cli(smoke ${_fade} 0 "fade: 8 rows, 2 step summaries, .* wrote .*fade.csv, fade-steps.csv, fade-summary.md"
         --out ${_out} --scenes hemisphere-sun --depths 2 --integrators mis --methods cosine,uniform --n 96
         --width 8 --height 6 --ref-spp 256 --threads 2)
fade_cli(bad_scene ${_fade} 1 "--scenes: unknown scene 'teapot' \\(valid: cornell-box, hemisphere-ao, hemisphere-sun\\)"
         --out ${_out} --scenes teapot)
fade_cli(bad_integrator ${_fade} 1 "--integrators: unknown integrator 'path'" --out ${_out} --integrators path)
fade_cli(bad_n ${_fade} 1 "--n: each must be in" --out ${_out} --n 1)
fade_cli(bad_out ${_fade} 1 "--out: '.*CMakeLists.txt' is not a folder" --out ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
fade_cli(render_bad_path_seed $<TARGET_FILE:render> 1 "--path-seed: expected an integer in \\[0, 2\\^64 - 1\\], got '-3'"
         ${CMAKE_SOURCE_DIR}/scenes/hemisphere/hemisphere-ao.json -o ${_out}/x.exr --path-seed -3)
