// Runs every Check suite of the SITL runtime. Run from the top directory, with
// FCSWARM_SITL_BIN naming the directory of fcswarm-plant/-node/-batch/-logger
// (sitl/runtime.mk does both).
#include <cstdlib>

#include "runtime_test.h"

int main()
{
    SRunner* sr = srunner_create(msgmap_suite());
    srunner_add_suite(sr, bus_suite());
    srunner_add_suite(sr, netmodel_suite());
    srunner_add_suite(sr, batch_suite());
    srunner_add_suite(sr, protocol_suite());
    srunner_add_suite(sr, eventlog_suite());
    srunner_add_suite(sr, logchain_suite());
    srunner_add_suite(sr, rxcounts_suite());
    srunner_add_suite(sr, run_summary_suite());
    srunner_add_suite(sr, rx_suite());
    srunner_add_suite(sr, node_auth_suite());
    srunner_add_suite(sr, udpm_suite());
    srunner_add_suite(sr, runkey_suite());
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
