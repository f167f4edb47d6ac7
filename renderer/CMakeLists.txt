# The Embree path tracer: library sph_renderer + executable `render`.
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

add_library(sph_renderer STATIC
  scene.cpp scene_load.cpp bsdf.cpp render.cpp trace.cpp image_io.cpp)
target_include_directories(sph_renderer PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_renderer PUBLIC sph_samplers embree PkgConfig::OIIO tinyobjloader::tinyobjloader
  TBB::tbb nlohmann_json::nlohmann_json)

add_executable(render main.cpp)
target_link_libraries(render PRIVATE sph_renderer sph_convergence CLI11::CLI11)
