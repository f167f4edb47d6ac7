# The texture kinds of renderer/textures on their own: lookups, wrap modes, the bilinear filter,
# sRGB decoding, scale/invert and the compositions, against values computed by hand.
add_executable(test_textures test_textures.cpp)
target_link_libraries(test_textures PRIVATE sph_renderer GTest::gtest GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_textures DISCOVERY_TIMEOUT 60)

# Textures in scenes: hit texture coordinates, a checkerboard through known pixels in every scene
# format, the bundled pbrt-v4 / Mitsuba 3 textured twins, refusals (test_textured_scenes.cpp).
if(TARGET sph_imgcheck)
  add_executable(test_textured_scenes test_textured_scenes.cpp)
  target_link_libraries(test_textured_scenes PRIVATE sph_renderer sph_imgcheck GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_textured_scenes PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
  gtest_discover_tests(test_textured_scenes DISCOVERY_TIMEOUT 60)
endif()
