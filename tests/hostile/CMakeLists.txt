# Hostile inputs and careless use: loader unit tests, CLI tests of render and convergence, and the
# "inputs from hell" suite (generated deep nesting, huge counts, long names, special files,
# encodings). Tests whose name contains "Slow" get the `slow` label (skipped by the ASan pass).
if(NOT TARGET sph_renderer)
  return()
endif()
add_executable(test_hostile test_loaders.cpp test_cli.cpp test_from_hell.cpp)
target_link_libraries(test_hostile PRIVATE sph_renderer GTest::gtest GTest::gtest_main)
target_compile_definitions(test_hostile PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}"
                           SPH_RENDER_EXE="$<TARGET_FILE:render>")
add_dependencies(test_hostile render)
if(TARGET convergence)
  add_dependencies(test_hostile convergence)
  target_compile_definitions(test_hostile PRIVATE SPH_CONVERGENCE_EXE="$<TARGET_FILE:convergence>")
endif()
include(GoogleTest)
gtest_discover_tests(test_hostile TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_hostile TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
