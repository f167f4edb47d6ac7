# The `convergence` tool (needs sph_renderer): runs a study, stores it with sph_study
# (tools/study), distributes its runs over MPI ranks (study_dist) and writes its page (tools/report).

if(TARGET sph_renderer AND TARGET CLI11::CLI11)
  # Identity of the code that makes the images (see image_code_id.cmake).
  file(GLOB_RECURSE _image_sources CONFIGURE_DEPENDS
    ${SPH_SOURCE_DIR}/renderer/*.cpp ${SPH_SOURCE_DIR}/renderer/*.h
    ${SPH_SOURCE_DIR}/samplers/*.cpp ${SPH_SOURCE_DIR}/samplers/*.h ${SPH_SOURCE_DIR}/samplers/*.def)
  list(SORT _image_sources)
  set(_list_file ${CMAKE_CURRENT_BINARY_DIR}/image_sources.txt)
  file(WRITE ${_list_file} "${_image_sources}")
  set(_id_header ${CMAKE_CURRENT_BINARY_DIR}/generated/image_code_id.h)
  add_custom_command(OUTPUT ${_id_header} ${CMAKE_CURRENT_BINARY_DIR}/image_code_id.stamp
    COMMAND ${CMAKE_COMMAND} -DLIST_FILE=${_list_file} -DOUT=${_id_header} -DROOT=${SPH_SOURCE_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/image_code_id.cmake
    COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/image_code_id.stamp
    DEPENDS ${_image_sources} ${CMAKE_CURRENT_SOURCE_DIR}/image_code_id.cmake
    COMMENT "convergence: hashing renderer and sampler sources")
  add_executable(convergence main.cpp study.cpp study_dist.cpp ${_id_header})
  target_include_directories(convergence PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(convergence PRIVATE sph_render_options sph_study sph_mpi_render sph_renderer sph_discrepancy sph_samplers sph_datadir
    sph_report CLI11::CLI11 Threads::Threads)
elseif(NOT TARGET sph_renderer)
  message(STATUS "convergence: sph_renderer not available, the tool is not built")
endif()
