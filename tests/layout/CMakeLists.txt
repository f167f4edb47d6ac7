# The layering of the source tree: which folder may include which (reads every #include).
add_executable(test_layers test_layers.cpp)
target_link_libraries(test_layers PRIVATE GTest::gtest_main)
target_compile_definitions(test_layers PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
gtest_discover_tests(test_layers DISCOVERY_TIMEOUT 60)
