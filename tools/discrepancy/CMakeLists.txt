# The discrepancy CLI and the paper readings it investigates.
if(NOT TARGET CLI11::CLI11)
  message(STATUS "discrepancy: CLI11 not found, the discrepancy tool is not built")
  return()
endif()
add_library(sph_disc_readings STATIC readings.cpp)
target_link_libraries(sph_disc_readings PUBLIC sph_discrepancy)
target_include_directories(sph_disc_readings PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(discrepancy main.cpp)
target_link_libraries(discrepancy PRIVATE sph_disc_readings sph_datadir sph_common sph_mpi CLI11::CLI11)
