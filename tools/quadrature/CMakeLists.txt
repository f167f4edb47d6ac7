# The quadrature tool: worst-case errors, exact error identities, the quadrature study.
if(NOT TARGET CLI11::CLI11)
  message(STATUS "quadrature: CLI11 not found, the quadrature tool is not built")
  return()
endif()
add_library(sph_quadrature STATIC functions.cpp experiments.cpp io.cpp study.cpp)
target_link_libraries(sph_quadrature PUBLIC sph_worst_case sph_common)
target_include_directories(sph_quadrature PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(quadrature main.cpp)
target_link_libraries(quadrature PRIVATE sph_quadrature sph_datadir CLI11::CLI11)
