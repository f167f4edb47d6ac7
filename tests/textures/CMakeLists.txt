# The texture kinds of renderer/textures on their own: lookups, wrap modes, the bilinear filter,
# sRGB decoding, scale/invert and the compositions, against values computed by hand.
add_executable(test_textures test_textures.cpp)
target_link_libraries(test_textures PRIVATE sph_renderer GTest::gtest GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(test_textures DISCOVERY_TIMEOUT 60)
