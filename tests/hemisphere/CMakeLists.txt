# A render that is one hemisphere integral per pixel, checked against the quadrature tool.
add_executable(test_hemisphere test_hemisphere.cpp)
target_link_libraries(test_hemisphere PRIVATE sph_renderer GTest::gtest GTest::gtest_main)
target_include_directories(test_hemisphere PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_hemisphere PRIVATE
  SPH_SOURCE_DIR="${SPH_SOURCE_DIR}" SPH_RENDER_EXE="$<TARGET_FILE:render>"
  SPH_QUADRATURE_EXE="$<TARGET_FILE:quadrature>")
add_dependencies(test_hemisphere render quadrature)
include(GoogleTest)
gtest_discover_tests(test_hemisphere DISCOVERY_TIMEOUT 60)
