include(GoogleTest)
if(NOT TARGET sph_quadrature)
  return()
endif()
add_executable(test_quadrature test_worst_case.cpp test_functions.cpp)
target_link_libraries(test_quadrature PRIVATE sph_quadrature GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_quadrature DISCOVERY_TIMEOUT 60)

# The identities by Monte Carlo over thousands of random integrands (seconds in Release).
add_executable(test_quadrature_identities test_identities.cpp)
target_link_libraries(test_quadrature_identities PRIVATE sph_quadrature GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_quadrature_identities DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow)

# CLI: exit codes and messages for good and bad input.
if(TARGET quadrature AND TARGET discrepancy)
  set(_d ${CMAKE_CURRENT_SOURCE_DIR}/data)
  function(quad_cli name rc regex)
    add_test(NAME quadrature_cli.${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:quadrature> "-DARGS=${ARGN}" -DRC=${rc} "-DREGEX=${regex}"
                     -P ${CMAKE_SOURCE_DIR}/tests/common/run_cli.cmake)
  endfunction()
  # Octahedron: D = 0.0666868015587688 (closed form), wce = sqrt(4 pi) D = 0.23639...
  quad_cli(wce_octahedron 0 "measure sphere weights equal .* D 0\\.066686801[0-9]* wce 0\\.23639855" wce ${_d}/octahedron.csv)
  quad_cli(wce_nonunit 1 "nonunit.csv:3: not a unit vector" wce ${_d}/nonunit.csv)
  quad_cli(wce_bad_measure 1 "--measure: unknown measure 'torus'" wce ${_d}/octahedron.csv --measure torus)
  quad_cli(wce_bad_weights 1 "--weights: expected equal or pdf:METHOD" wce ${_d}/octahedron.csv --weights uniform)
  quad_cli(wce_bad_method 1 "--weights: .*nosuch" wce ${_d}/octahedron.csv --weights pdf:nosuch)
  quad_cli(wce_not_covered 1 "below.csv:3: --weights pdf:cosine: the pdf on the hemisphere is 0"
           wce ${_d}/below.csv --measure hemisphere --weights pdf:cosine)
  quad_cli(wce_sphere_by_hemisphere 1 "--measure sphere is not covered by --weights pdf:uniform on the hemisphere"
           wce ${_d}/octahedron.csv --weights pdf:uniform --domain hemisphere)
  quad_cli(wce_missing 1 "cannot open" wce ${_d}/does-not-exist.csv)
  quad_cli(eval_bad_function 1 "--function: unknown function 'gauss'" eval ${_d}/octahedron.csv --function gauss)
  quad_cli(eval_octahedron 0 "function harmonic:l=2 .* exact 0 error [-0-9.e+]+\n" eval ${_d}/octahedron.csv --function harmonic:l=2)
  quad_cli(gp_bad_m 1 "--functions: must be in" gp ${_d}/octahedron.csv --functions 1)
  quad_cli(caps_ok 0 "caps 1000 .* ratio [0-9.]+\n" caps ${_d}/octahedron.csv --caps 1000)
  quad_cli(study_bad_method 1 "--methods: .*nosuch" study --methods nosuch --csv out.csv)
  quad_cli(study_bad_range 1 "--n-max: must be >= --n-min" study --n-min 192 --n-max 96 --csv out.csv)
  quad_cli(study_bad_engine 1 "--pair-sums: expected fused or separate" study --pair-sums simd --csv out.csv)
  quad_cli(help 0 "wce.*eval.*gp.*caps.*study" --help)
endif()
