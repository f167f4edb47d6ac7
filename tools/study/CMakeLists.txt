# The convergence study's data: error metrics, the CSV store of runs and the analysis of series
# (sph_study, no renderer needed). The convergence tool writes it; the report reads it.
add_library(sph_study STATIC metrics.cpp store.cpp analysis.cpp)
target_include_directories(sph_study PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Boost REQUIRED)  # Boost.Math (header-only): Student t and normal quantiles
target_link_libraries(sph_study PUBLIC sph_image sph_common Boost::boost)
