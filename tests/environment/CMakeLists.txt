# Environment lights: the sphere <-> square mappings, the image maps' sampling (chi-square), the
# furnace per environment kind, unbiasedness against brute-force uniform sampling, the JSON keys
# and their errors, and the bundled sky maps (tests/environment/sky.h makes them).
add_executable(test_environment test_environment.cpp test_env_render.cpp ${SPH_SOURCE_DIR}/tests/physics/physics_util.cpp)
target_link_libraries(test_environment PRIVATE sph_renderer sph_testcommon GTest::gtest GTest::gtest_main)
target_compile_definitions(test_environment PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}" SPH_RENDER_EXE="$<TARGET_FILE:render>")
add_dependencies(test_environment render)
include(GoogleTest)
gtest_discover_tests(test_environment TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_environment TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
