# sph_image: the RGB float image type, EXR (OpenEXR) and PNG (libpng) files, and the error metrics
# (RMSE, relative MSE). OpenEXR and libpng are linked directly: OpenImageIO would add some 260
# shared libraries to the start-up of every tool.
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
add_library(sph_image STATIC exr.cpp png.cpp metrics.cpp decode.cpp)
target_include_directories(sph_image PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sph_image PUBLIC sph_common PRIVATE OpenEXR::OpenEXR PNG::PNG)
