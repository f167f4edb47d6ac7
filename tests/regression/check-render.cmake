# One image-regression test (cmake -P): render SCENE at low spp, then imgcheck the result against
# the stored reference with both variance images, and require imgcheck's exit code to be EXPECT
# (0 = the image matches, 1 = it does not; 2, bad input, never satisfies a test).
# Variables (-D): RENDER IMGCHECK SCENE WIDTH HEIGHT SAMPLER RNG SPP SEED INTEGRATOR MAX_DEPTH
#   REF REF_VAR ALPHA MIN_PASS VAR_FLOOR OUT_DIR EXPECT, optional ENV_RADIANCE (a JSON array that replaces the
#   radiance of the scene's environment light: a deliberately wrong scene for negative tests).
foreach(v RENDER IMGCHECK SCENE WIDTH HEIGHT SAMPLER RNG SPP SEED INTEGRATOR MAX_DEPTH REF REF_VAR ALPHA MIN_PASS
          VAR_FLOOR OUT_DIR EXPECT)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "check-render.cmake: -D${v}=... is required")
  endif()
endforeach()
foreach(f REF REF_VAR SCENE)
  if(NOT EXISTS "${${f}}")
    message(FATAL_ERROR "check-render.cmake: ${f} '${${f}}' does not exist (references: tools/imgcheck/make-references.sh)")
  endif()
endforeach()
file(REMOVE_RECURSE "${OUT_DIR}")
file(MAKE_DIRECTORY "${OUT_DIR}")

set(scene "${SCENE}")
if(DEFINED ENV_RADIANCE AND NOT ENV_RADIANCE STREQUAL "")
  # The modified copy lives in OUT_DIR, so the scene must not name files relative to its folder.
  file(READ "${SCENE}" json)
  string(JSON nLights ERROR_VARIABLE err LENGTH "${json}" lights)
  if(err)
    message(FATAL_ERROR "check-render.cmake: ${SCENE} has no 'lights' array: ${err}")
  endif()
  set(found OFF)
  math(EXPR last "${nLights} - 1")
  foreach(i RANGE ${last})
    string(JSON type GET "${json}" lights ${i} type)
    if(type STREQUAL "environment")
      string(JSON json SET "${json}" lights ${i} radiance "${ENV_RADIANCE}")
      set(found ON)
    endif()
  endforeach()
  if(NOT found)
    message(FATAL_ERROR "check-render.cmake: ${SCENE} has no environment light to modify")
  endif()
  set(scene "${OUT_DIR}/modified-scene.json")
  file(WRITE "${scene}" "${json}")
endif()

set(img "${OUT_DIR}/render.exr")
set(var "${OUT_DIR}/render-variance.exr")
execute_process(
  COMMAND "${RENDER}" "${scene}" --width ${WIDTH} --height ${HEIGHT} --sampler ${SAMPLER} --rng ${RNG} --spp ${SPP}
          --seed ${SEED} --integrator ${INTEGRATOR} --max-depth ${MAX_DEPTH} --threads 2 -o "${img}" --variance "${var}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "render failed (exit ${rc}):\n${out}")
endif()

execute_process(
  COMMAND "${IMGCHECK}" "${img}" --reference "${REF}" --variance "${REF_VAR}" --test-variance "${var}"
          --test-variance-floor ${VAR_FLOOR} --alpha ${ALPHA} --min-pass ${MIN_PASS} --heatmap "${OUT_DIR}/failures.png"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
message("${out}")
if(NOT rc STREQUAL "${EXPECT}")
  message(FATAL_ERROR "imgcheck exit ${rc}, expected ${EXPECT} (0 = match, 1 = mismatch, 2 = bad input); "
                      "images and heat map in ${OUT_DIR}")
endif()
