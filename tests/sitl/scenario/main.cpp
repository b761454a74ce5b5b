// Runs every Check suite of the scenario loader (from the top directory: the suites read
// sitl/scenarios/ and tests/sitl/scenario/).
#include <cstdlib>

#include "scenario_test.hpp"

int main()
{
    SRunner* sr = srunner_create(scenario_canonical_suite());
    srunner_add_suite(sr, scenario_schema_suite());
    srunner_add_suite(sr, scenario_errors_suite());
    srunner_add_suite(sr, scenario_cli_suite());
    srunner_add_suite(sr, scenario_limits_suite());
    srunner_add_suite(sr, scenario_keys_suite());
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
