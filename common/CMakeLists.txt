# sph_common: the small functions every tool shares (atomic output files, signal handling, string
# splitting, number formatting, hashing, the process CPU clock). Depends on nothing but the C++
# and POSIX libraries.
add_library(sph_common STATIC files.cpp signals.cpp strings.cpp clock.cpp memory.cpp)
target_include_directories(sph_common PUBLIC ${PROJECT_SOURCE_DIR})
