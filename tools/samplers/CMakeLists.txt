add_executable(samplers samplers_main.cpp)
target_link_libraries(samplers PRIVATE sph_samplers)
