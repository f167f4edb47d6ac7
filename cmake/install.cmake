# `cmake --install build --prefix P`: the tools into P/bin and the data they read into
# P/share/spheresample, laid out as in the source tree (data/paper, scenes, tools/plot_*.py).
# The build tree gets the same layout (build/share/spheresample, links into the sources), so the
# tools find their data the same way in both: relative to their own executable (tools/datadir).

# Every executable defined under tools/, and the renderer.
set(_sph_tools)
if(TARGET render)
  list(APPEND _sph_tools render)
endif()
get_property(_sph_tool_dirs DIRECTORY ${PROJECT_SOURCE_DIR}/tools PROPERTY SUBDIRECTORIES)
foreach(_d IN LISTS _sph_tool_dirs)
  get_property(_targets DIRECTORY ${_d} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_type ${_t} TYPE)
    if(_type STREQUAL "EXECUTABLE")
      list(APPEND _sph_tools ${_t})
    endif()
  endforeach()
endforeach()
install(TARGETS ${_sph_tools} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The data, by path relative to the data folder.
file(GLOB _sph_plot_scripts RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/plot_*.py)
set(_sph_data_dirs data/paper scenes)
set(_sph_data_files ${_sph_plot_scripts} tools/discrepancy/findings.md)
foreach(_d IN LISTS _sph_data_dirs)
  get_filename_component(_parent ${_d} DIRECTORY)
  install(DIRECTORY ${_d} DESTINATION ${SPH_DATA_INSTALL_DIR}/${_parent})
endforeach()
foreach(_f IN LISTS _sph_data_files)
  get_filename_component(_parent ${_f} DIRECTORY)
  install(FILES ${_f} DESTINATION ${SPH_DATA_INSTALL_DIR}/${_parent})
endforeach()

# Build-tree mirror: links to the sources, so edits to the data need no rebuild.
cmake_path(APPEND CMAKE_RUNTIME_OUTPUT_DIRECTORY ${SPH_DATA_FROM_BINDIR} OUTPUT_VARIABLE _stage)
cmake_path(NORMAL_PATH _stage)
foreach(_p IN LISTS _sph_data_dirs _sph_data_files)
  get_filename_component(_parent ${_stage}/${_p} DIRECTORY)
  file(MAKE_DIRECTORY ${_parent})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${_p} ${_stage}/${_p} SYMBOLIC)  # replaces a stale link
endforeach()
