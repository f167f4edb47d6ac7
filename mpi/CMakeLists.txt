# The distributed layer: MPI ranks share renders, studies and discrepancy sums. Built with Open MPI
# when find_package(MPI) finds it; without MPI the same API runs as one process.
#   sph_mpi         farm and collectives, distributed discrepancy (needs only sph_discrepancy)
#   sph_mpi_render  distributed render with checkpoints (needs the renderer)
find_package(MPI COMPONENTS C QUIET)
add_library(sph_mpi STATIC distributed.cpp discrepancy_dist.cpp)
target_include_directories(sph_mpi PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(sph_mpi PUBLIC sph_discrepancy sph_common Threads::Threads)
if(MPI_C_FOUND)
  message(STATUS "distributed runs: MPI ${MPI_C_VERSION} found")
  target_link_libraries(sph_mpi PRIVATE MPI::MPI_C)
  # C bindings only (the deprecated C++ bindings need libmpi_cxx).
  target_compile_definitions(sph_mpi PRIVATE SPH_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  set(SPH_MPI ON CACHE INTERNAL "sph_mpi is built with MPI")
else()
  message(STATUS "distributed runs: MPI not found, the tools run as one process")
  set(SPH_MPI OFF CACHE INTERNAL "sph_mpi is built with MPI")
endif()

if(TARGET sph_renderer)
  add_library(sph_mpi_render STATIC render_dist.cpp)
  target_link_libraries(sph_mpi_render PUBLIC sph_mpi sph_renderer)
endif()
