# The discrepancy engine: D(N) of point sets and weighted kernel double sums (pairSum), on the
# sampler library's Vec3. The SIMD kernels are one Highway source (kernels.cpp) compiled for every
# x86 SIMD target and picked at run time, so no per-file -m flags are needed.
find_package(hwy REQUIRED CONFIG)
add_library(sph_discrepancy STATIC
  discrepancy.cpp
  kernels.cpp
  pair_sum.cpp)
target_include_directories(sph_discrepancy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sph_discrepancy PUBLIC sph_samplers TBB::tbb PRIVATE hwy::hwy)
set_target_properties(sph_discrepancy PROPERTIES POSITION_INDEPENDENT_CODE ON)
