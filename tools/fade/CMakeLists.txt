# The fade study: renders from one hemisphere quadrature per pixel to full path tracing, ranked by
# the discrepancies of their direction sets (sph_fade_stats needs neither renderer nor CLI).
add_library(sph_fade_stats STATIC stats.cpp)
target_include_directories(sph_fade_stats PUBLIC ${PROJECT_SOURCE_DIR})
if(NOT TARGET sph_renderer OR NOT TARGET CLI11::CLI11)
  message(STATUS "fade: sph_renderer or CLI11 not available, building only sph_fade_stats")
  return()
endif()
add_library(sph_fade STATIC fade.cpp)
target_include_directories(sph_fade PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sph_fade PUBLIC sph_fade_stats sph_renderer sph_worst_case sph_image sph_common sph_datadir TBB::tbb)
add_executable(fade main.cpp)
target_link_libraries(fade PRIVATE sph_fade sph_datadir sph_common CLI11::CLI11)
