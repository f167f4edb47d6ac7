# Convergence study: error metrics, CSV store and report (sph_convergence, no renderer needed) and
# the `convergence` tool (needs sph_renderer).
add_library(sph_convergence STATIC metrics.cpp store.cpp analysis.cpp)
target_include_directories(sph_convergence PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Boost REQUIRED)  # Boost.Math (header-only): Student t and normal quantiles
target_link_libraries(sph_convergence PUBLIC Boost::boost)

if(TARGET sph_renderer AND TARGET CLI11::CLI11)
  add_executable(convergence main.cpp study.cpp)
  target_link_libraries(convergence PRIVATE sph_convergence sph_renderer sph_samplers CLI11::CLI11 Threads::Threads)
  # Where the plot script lives, for --plots.
  target_compile_definitions(convergence PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
elseif(NOT TARGET sph_renderer)
  message(STATUS "convergence: sph_renderer not available, building only the sph_convergence library")
endif()
