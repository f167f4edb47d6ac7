include(GoogleTest)
add_executable(test_discrepancy test_engine.cpp test_pair_sum.cpp)
target_link_libraries(test_discrepancy PRIVATE sph_discrepancy GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_discrepancy DISCOVERY_TIMEOUT 60)

# The potentials, constants and zonal integrals of the worst-case error library.
add_executable(test_potentials test_potentials.cpp)
target_link_libraries(test_potentials PRIVATE sph_worst_case GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_potentials DISCOVERY_TIMEOUT 60)

# Statistical and large-N value checks (seconds in Release, much slower under ASan).
add_executable(test_discrepancy_values test_values.cpp)
target_link_libraries(test_discrepancy_values PRIVATE sph_discrepancy GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_discrepancy_values DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow)

# CLI: exit codes and messages for good and bad input.
if(TARGET discrepancy)
  set(_d ${CMAKE_CURRENT_SOURCE_DIR}/data)
  function(disc_cli name rc regex)
    add_test(NAME discrepancy_cli.${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:discrepancy> "-DARGS=${ARGN}" -DRC=${rc} "-DREGEX=${regex}"
                     -P ${CMAKE_SOURCE_DIR}/tests/common/run_cli.cmake)
  endfunction()
  # Octahedron: S = 6 + 6 (4 (1 - 2 ln(1 + 1/sqrt 2)) + 1 - 2 ln 2), D = 0.0666868015587688 (closed form)
  disc_cli(eval_octahedron 0 "N 6\nD 0\\.066686801558768" eval ${_d}/octahedron.csv)
  disc_cli(eval_bad_field 2 "bad_field.csv:6: field 2 'abc' is not a number" eval ${_d}/bad_field.csv)
  disc_cli(eval_bad_count 2 "bad_count.csv:2: expected 3 comma-separated" eval ${_d}/bad_count.csv)
  disc_cli(eval_zero 2 "zero.csv:2: the zero vector" eval ${_d}/zero.csv)
  disc_cli(eval_nan 2 "nan.csv:2: field 1" eval ${_d}/nan.csv)
  disc_cli(eval_missing 2 "cannot open" eval ${_d}/does-not-exist.csv)
  disc_cli(points_bad_method 2 "unknown|valid" points --method nosuch --rng halton --n 96)
  disc_cli(points_bad_n 2 "--n: must be >= 1" points --method cosine --rng halton --n 0)
  disc_cli(points_bad_domain 2 "--domain" points --method cosine --rng halton --n 96 --domain torus)
  disc_cli(points_ok 0 "^[-0-9.e]+,[-0-9.e]+,[-0-9.e]+\n" points --method cosine --rng halton --n 4 --domain hemisphere)
  disc_cli(table_bad_rng 2 "--rngs" table --rngs nosuch --n-max 96)
  disc_cli(table_bad_range 2 "--n-max: must be >= --n-min" table --n-min 192 --n-max 96)
  disc_cli(table_bad_paper 2 "bad_paper.csv:3: expected method,rng,N,D" table --compare-paper --paper-csv ${_d}/bad_paper.csv --n-max 96)
  disc_cli(table_compare 0 "cosine.*\n +96 +0\\.[0-9]+ +0\\.142024" table --methods cosine --rngs lfg --n-max 96 --compare-paper)
  disc_cli(help_table 0 "--compare-paper" table --help)
  # Beside a method whose column the library does not reproduce, the reading that does.
  disc_cli(table_compare_reading 0 "note: the paper's column is the reading 'systematic: indexed arrays, n1 <= n2' .*its D / paper is 0\\.9[89][0-9] \\.\\.\\. 1\\.00[0-9]"
           table --methods systematic --rngs halton --n-max 384 --compare-paper)
  # The data folder: SPH_DATA_DIR overrides the one beside the executable (a checkout works as one);
  # a folder without the table is reported against the option that defaults to it.
  function(disc_cli_env name env rc regex)
    add_test(NAME discrepancy_cli.${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:discrepancy> "-DARGS=${ARGN}" -DRC=${rc} "-DREGEX=${regex}"
                     "-DENV=${env}" -P ${CMAKE_SOURCE_DIR}/tests/common/run_cli.cmake)
  endfunction()
  disc_cli_env(data_dir_checkout "SPH_DATA_DIR=${PROJECT_SOURCE_DIR}" 0 "
 +96 +0\\.[0-9]+ +0\\.142024"
               table --methods cosine --rngs lfg --n-max 96 --compare-paper)
  disc_cli_env(data_dir_missing "SPH_DATA_DIR=${CMAKE_CURRENT_BINARY_DIR}/no-such-folder" 2
               "--paper-csv: data file '.*figure2-discrepancy.csv' not found \\(from SPH_DATA_DIR\\)"
               table --methods cosine --rngs lfg --n-max 96 --compare-paper)
endif()
