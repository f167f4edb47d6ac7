# The image layer (image/): EXR and PNG files, header checks, and bit-exactness against the
# OpenImageIO writer the tools used before (when OpenImageIO is installed).
include(GoogleTest)
find_package(OpenEXR CONFIG REQUIRED)
pkg_check_modules(OIIO IMPORTED_TARGET OpenImageIO)
add_executable(test_image test_image.cpp)
target_link_libraries(test_image PRIVATE sph_image OpenEXR::OpenEXR GTest::gtest_main)
target_compile_definitions(test_image PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
if(OIIO_FOUND)
  target_link_libraries(test_image PRIVATE PkgConfig::OIIO)
  target_compile_definitions(test_image PRIVATE SPH_HAVE_OIIO=1)
endif()
gtest_discover_tests(test_image DISCOVERY_TIMEOUT 60)
