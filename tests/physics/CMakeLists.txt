# Renderer-level statistical and numerical verification: furnace scenes, energy per
# material, index-matched glass, unbiasedness of every sampler, numerical hard cases.
# Tiny images and fixed seeds: the non-slow part runs in well under a minute (Release, 2 cores).
add_executable(test_physics
  physics_util.cpp test_furnace.cpp test_energy.cpp test_hard_cases.cpp test_unbiased.cpp test_path_sampling.cpp
  test_lights.cpp)
target_link_libraries(test_physics PRIVATE sph_renderer GTest::gtest GTest::gtest_main)
target_compile_definitions(test_physics PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
include(GoogleTest)
# Test names containing "Slow" carry the `slow` label (skipped by the ASan pass).
gtest_discover_tests(test_physics TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_physics TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
