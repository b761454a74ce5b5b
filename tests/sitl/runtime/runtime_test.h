/* Check suites of the SITL runtime (tests/sitl/runtime/). */
#ifndef RUNTIME_TEST_H
#define RUNTIME_TEST_H

#include <check.h>

#ifdef __cplusplus
extern "C" {
#endif

Suite *msgmap_suite(void);   /* test_msgmap.c: config round trip, the other mappings, fc_node */
Suite *bus_suite(void);      /* test_bus.c: URL derivation */
Suite *batch_suite(void);    /* test_batch.cpp: fcswarm-batch and its log */
Suite *protocol_suite(void); /* test_protocol.cpp: plant + nodes as real processes */
Suite *eventlog_suite(void); /* test_eventlog.cpp: the batch's event-log writer against LCM's */
Suite *logchain_suite(void); /* test_logchain.cpp: the log authentication chain of that writer */
Suite *rxcounts_suite(void); /* test_rxcounts.c: fc_node_count_rx into telemetry_t auth_* */
Suite *run_summary_suite(void); /* test_run_summary.cpp: the batch's hull distance */
Suite *rx_suite(void);       /* test_rx.c: the checked-decode layer, every malformed class */
Suite *netmodel_suite(void); /* test_netmodel.c: the [network] model and fc_node's use of it */
Suite *node_auth_suite(void); /* test_node_auth.c: signing and verifying in fc_node */
Suite *udpm_suite(void);     /* test_udpm.cpp: LCM datagrams received without LCM's thread */
Suite *runkey_suite(void);   /* test_runkey.c: the run key and its tag trailer */

#ifdef __cplusplus
}
#endif

#endif
