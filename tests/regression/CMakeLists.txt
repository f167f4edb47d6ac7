# Image regression: each bundled scene of tests/references/manifest.txt is rendered at low spp with
# several samplers and compared by imgcheck (per-pixel z-test, both variances) with its stored
# reference; negative tests render a deliberately wrong image and require imgcheck to reject it.
if(NOT TARGET render OR NOT TARGET imgcheck)
  message(STATUS "tests/regression: skipped (needs the render and imgcheck targets)")
  return()
endif()

set(_refdir ${SPH_SOURCE_DIR}/tests/references)
set(_manifest ${_refdir}/manifest.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_manifest})
file(STRINGS ${_manifest} _lines)
set(_scenes)
foreach(_l IN LISTS _lines)
  string(STRIP "${_l}" _l)
  if(_l STREQUAL "" OR _l MATCHES "^#")
    continue()
  endif()
  string(REGEX REPLACE "[ \t]+" ";" _f "${_l}")
  list(POP_FRONT _f _key)
  if(_key STREQUAL "scene")
    list(LENGTH _f _n)
    if(_n LESS 4 OR _n GREATER 5)
      message(FATAL_ERROR "${_manifest}: bad scene line '${_l}' (want: scene NAME FILE WIDTH HEIGHT [REF-SAMPLER])")
    endif()
    list(JOIN _f "|" _s)
    list(APPEND _scenes "${_s}")
  else()
    set(_m_${_key} ${_f})
  endif()
endforeach()
foreach(_k ref-spp integrator max-depth test-spp test-seed test-samplers alpha min-pass)
  if(NOT DEFINED _m_${_k})
    message(FATAL_ERROR "${_manifest}: missing key '${_k}'")
  endif()
endforeach()

# The reference estimator's variance at the test's spp bounds the test variance from below.
math(EXPR _varFloor "${_m_ref-spp} / ${_m_test-spp}")
set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/check-render.cmake)
# Under ASan+UBSan (a Debug build, far slower) only one positive and the negative tests stay fast.
set(_fastInSanitize "regression.cornell-box.cosine-mt19937")

# NAME SCENE-FILE WIDTH HEIGHT SAMPLER RNG SPP SEED MAX-DEPTH EXPECT [ENV_RADIANCE]
function(sph_regression_test name file width height sampler rng spp seed depth expect)
  set(_extra)
  if(ARGC GREATER 10)
    set(_extra -DENV_RADIANCE=${ARGV10})
  endif()
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DRENDER=$<TARGET_FILE:render> -DIMGCHECK=$<TARGET_FILE:imgcheck>
      -DSCENE=${SPH_SOURCE_DIR}/${file} -DWIDTH=${width} -DHEIGHT=${height} -DSAMPLER=${sampler} -DRNG=${rng}
      -DSPP=${spp} -DSEED=${seed} -DINTEGRATOR=${_m_integrator} -DMAX_DEPTH=${depth}
      -DREF=${_refdir}/${_refname}.exr -DREF_VAR=${_refdir}/${_refname}-variance.exr
      -DALPHA=${_m_alpha} -DMIN_PASS=${_m_min-pass} -DVAR_FLOOR=${_varFloor} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/out/${name}
      -DEXPECT=${expect} ${_extra} -P ${_driver})
  set(_labels regression)
  if(SPH_SANITIZE AND NOT name IN_LIST _fastInSanitize AND expect EQUAL 0)
    list(APPEND _labels slow)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${_labels}" PROCESSORS 2 TIMEOUT 300)
endfunction()

foreach(_s IN LISTS _scenes)
  string(REPLACE "|" ";" _s "${_s}")
  list(GET _s 0 _refname)
  list(GET _s 1 _file)
  list(GET _s 2 _w)
  list(GET _s 3 _h)
  set(_sceneFile_${_refname} ${_file})
  set(_size_${_refname} ${_w} ${_h})
  foreach(_pair IN LISTS _m_test-samplers)
    string(REPLACE "/" ";" _p "${_pair}")
    list(GET _p 0 _sampler)
    list(GET _p 1 _rng)
    sph_regression_test(regression.${_refname}.${_sampler}-${_rng} ${_file} ${_w} ${_h} ${_sampler} ${_rng}
      ${_m_test-spp} ${_m_test-seed} ${_m_max-depth} 0)
  endforeach()
endforeach()

# Negative tests: a renderer that drops energy (paths cut at 2 scattering events instead of the
# reference's depth) and a scene whose environment is 10% brighter than the reference's must both be
# rejected (imgcheck exit 1), with the first sampler pair and the same low spp as above.
list(GET _m_test-samplers 0 _pair)
string(REPLACE "/" ";" _p "${_pair}")
list(GET _p 0 _sampler)
list(GET _p 1 _rng)
set(_refname cornell-box)
sph_regression_test(regression.negative.cornell-box-depth2 ${_sceneFile_cornell-box} ${_size_cornell-box}
  ${_sampler} ${_rng} ${_m_test-spp} ${_m_test-seed} 2 1)
set(_refname glass-sphere)
sph_regression_test(regression.negative.glass-sphere-env-plus10pct ${_sceneFile_glass-sphere} ${_size_glass-sphere}
  ${_sampler} ${_rng} ${_m_test-spp} ${_m_test-seed} ${_m_max-depth} 1 "[0.088,0.099,0.132]")
