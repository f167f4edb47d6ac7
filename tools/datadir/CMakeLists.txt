# Data and interpreter lookup for the installed tools (no source path is compiled in).
add_library(sph_datadir STATIC datadir.cpp)
target_include_directories(sph_datadir PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sph_datadir PRIVATE sph_common)
target_compile_definitions(sph_datadir PRIVATE SPH_DATA_FROM_BINDIR="${SPH_DATA_FROM_BINDIR}"
                                               SPH_CONFIGURED_PYTHON="${SPH_CONFIGURED_PYTHON}")
