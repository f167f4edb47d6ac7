# Renderer tests (GoogleTest). Tiny images keep the whole suite well under two minutes (Release).
add_executable(test_renderer test_scene.cpp test_render.cpp test_cli.cpp test_outputs.cpp test_lights.cpp
  test_light_bvh.cpp test_materials.cpp test_disk.cpp test_render_identity.cpp test_ray_packets.cpp test_path_seed.cpp)
target_link_libraries(test_renderer PRIVATE sph_renderer GTest::gtest GTest::gtest_main)
target_compile_definitions(test_renderer PRIVATE
  SPH_SOURCE_DIR="${SPH_SOURCE_DIR}" SPH_RENDER_EXE="$<TARGET_FILE:render>")
add_dependencies(test_renderer render)
include(GoogleTest)
# Tests whose name contains "Slow" get the `slow` label (skipped by the ASan pass).
gtest_discover_tests(test_renderer TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_renderer TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
