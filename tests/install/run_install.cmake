# Installs BUILD_DIR into a temporary prefix, relocates it, checks that no installed file names
# SOURCE_DIR, then runs the installed tools from a folder outside both trees.
function(fail msg)
  if(tmp)
    file(REMOVE_RECURSE ${tmp})
  endif()
  message(FATAL_ERROR "${msg}")
endfunction()

execute_process(COMMAND mktemp -d -t spheresample-install-XXXXXX OUTPUT_VARIABLE tmp
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR tmp STREQUAL "")
  message(FATAL_ERROR "mktemp failed")
endif()
cmake_path(IS_PREFIX SOURCE_DIR ${tmp} NORMALIZE inside)
if(inside)
  fail("temporary folder ${tmp} lies inside the source tree")
endif()

# --strip: debug information (Debug / ASan builds) names the build tree by design; the path check
# below is about the strings the programs themselves contain.
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${tmp}/stage --strip
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  fail("cmake --install failed (${rc}): ${err}")
endif()
# Relocate: the tools must find their data relative to where they are now, not where they were installed.
file(RENAME ${tmp}/stage ${tmp}/prefix)
set(prefix ${tmp}/prefix)

foreach(tool render discrepancy samplers imgcheck convergence)
  if(NOT EXISTS ${prefix}/${BINDIR}/${tool})
    fail("${tool} was not installed into ${prefix}/${BINDIR}")
  endif()
endforeach()
foreach(f data/paper/figure2-discrepancy.csv scenes/cornell-box/cornell-box.json tools/plot_discrepancy.py
          tools/plot_convergence.py tools/discrepancy/findings.md)
  if(NOT EXISTS ${prefix}/${DATADIR}/${f})
    fail("${DATADIR}/${f} was not installed")
  endif()
endforeach()

# No installed file may name the source tree (the build tree lies inside it with the presets; it is
# checked too when it does not).
set(path_checks)
if(CHECK_PATHS)
  set(path_checks ${SOURCE_DIR} ${BUILD_DIR})
endif()
foreach(dir IN LISTS path_checks)
  execute_process(COMMAND grep -rlF ${dir} ${prefix} OUTPUT_VARIABLE hits RESULT_VARIABLE rc)
  if(rc EQUAL 0)
    fail("installed files contain the path ${dir}:\n${hits}")
  elseif(NOT rc EQUAL 1)
    fail("grep failed (${rc})")
  endif()
endforeach()

# Run from an unrelated folder, without the variables that would point the tools elsewhere.
file(MAKE_DIRECTORY ${tmp}/cwd)
set(run ${CMAKE_COMMAND} -E env --unset=SPH_DATA_DIR --unset=SPH_PYTHON)
execute_process(COMMAND ${run} ${prefix}/${BINDIR}/render ${prefix}/${DATADIR}/scenes/cornell-box/cornell-box.json
                        --spp 2 --width 24 --height 24 -o out.exr
                WORKING_DIRECTORY ${tmp}/cwd RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${tmp}/cwd/out.exr)
  fail("installed render failed (${rc}):\n${out}\n${err}")
endif()
file(SIZE ${tmp}/cwd/out.exr size)
if(size LESS 1000)
  fail("installed render wrote a ${size}-byte image")
endif()

# The paper's D for cosine / RNG-1 at N = 96 is 0.142024: read from the installed table.
execute_process(COMMAND ${run} ${prefix}/${BINDIR}/discrepancy table --methods cosine --rngs lfg --n-max 96
                        --compare-paper --report report.md
                WORKING_DIRECTORY ${tmp}/cwd RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "cosine.*\n +96 +0\\.[0-9]+ +0\\.142024")
  fail("installed discrepancy table --compare-paper failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${tmp}/cwd/report.md report)
if(NOT report MATCHES "## 3. Findings")
  fail("the report lacks the installed findings")
endif()

# With the data folder gone, the tool says which file it misses instead of failing obscurely.
file(REMOVE_RECURSE ${prefix}/${DATADIR})
execute_process(COMMAND ${run} ${prefix}/${BINDIR}/discrepancy table --methods cosine --rngs lfg --n-max 96
                        --compare-paper
                WORKING_DIRECTORY ${tmp}/cwd RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--paper-csv: data file '.*figure2-discrepancy.csv' not found")
  fail("missing data: expected exit 2 naming the file, got ${rc}:\n${err}")
endif()

file(REMOVE_RECURSE ${tmp})
