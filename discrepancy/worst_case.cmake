# Worst-case errors and cap discrepancies for any zonal target measure and weights
# (worst_case.*, potentials.*, cap.*). Included from the top-level CMakeLists.txt.
find_package(Boost REQUIRED)  # header-only Boost.Math quadrature (libboost-dev)
add_library(sph_worst_case STATIC
  ${CMAKE_CURRENT_LIST_DIR}/worst_case.cpp
  ${CMAKE_CURRENT_LIST_DIR}/potentials.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cap.cpp)
target_include_directories(sph_worst_case PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(sph_worst_case PUBLIC sph_discrepancy sph_samplers TBB::tbb Boost::headers)
set_target_properties(sph_worst_case PROPERTIES POSITION_INDEPENDENT_CODE ON)
