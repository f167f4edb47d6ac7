# Build needs of the discrepancy engine (included by samplers/CMakeLists.txt).
# SIMD kernels get their own instruction-set flags; the driver picks one at run time
# (__builtin_cpu_supports), so the library still runs on CPUs without AVX2/AVX-512.
pkg_check_modules(SPH_SLEEF REQUIRED IMPORTED_TARGET sleef)
target_link_libraries(sph_samplers PUBLIC TBB::tbb PRIVATE PkgConfig::SPH_SLEEF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/discrepancy_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/discrepancy_avx512.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma")
endif()
