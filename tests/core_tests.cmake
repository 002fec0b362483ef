# tests/core_tests.cmake -- unit tests of core/, one cmocka program per module.
# Included from tests/CMakeLists.txt, which defines gw_add_test(name): it builds
# tests/<name>.c against gw_core and cmocka, runs it in the source tests/ folder and
# sets GW_TEST_DATA=<source>/tests/data (the LAMMPS dumps are in data/lammps/).
gw_add_test(test_lammps)
gw_add_test(test_cells)
gw_add_test(test_rng)
gw_add_test(test_select)
