# imgcheck: per-pixel z-test of a render against a reference + variance (Mitsuba-3 style).
find_package(Boost 1.74 REQUIRED COMPONENTS headers)
add_library(sph_imgcheck STATIC imgcheck.cpp)
target_include_directories(sph_imgcheck PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sph_imgcheck PUBLIC sph_image sph_common Boost::headers)
add_executable(imgcheck main.cpp)
target_link_libraries(imgcheck PRIVATE sph_imgcheck CLI11::CLI11)
