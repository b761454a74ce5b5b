// fcswarm-scenario: check and dump (the CLI's path comes from FCSWARM_SCENARIO_CLI).
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "scenario_test.hpp"

namespace {

struct Run {
    int status;       // exit status
    std::string out;  // captured stream
};

Run run(const std::string& cmd)
{
    Run r{-1, ""};
    FILE* p = popen(cmd.c_str(), "r");
    ck_assert_msg(p != nullptr, "popen(%s)", cmd.c_str());
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

std::string cli()
{
    const char* c = std::getenv("FCSWARM_SCENARIO_CLI");
    return c != nullptr ? c : "build/host/sitl/fcswarm-scenario";
}

}  // namespace

START_TEST(test_check_ok)
{
    const Run r = run(cli() + " check sitl/scenarios/cubic.toml 2>&1");
    ck_assert_int_eq(r.status, 0);
    ck_assert_str_eq(r.out.c_str(),
                     "ok cubic: 12 UAVs (8 leaders, 4 followers), 20000 steps of 0.01 s (200 s), seed 1, 34 edges, "
                     "controller preset default\n");
}
END_TEST

START_TEST(test_check_refused)
{
    const std::string f = "tests/sitl/scenario/bad/missing_key.toml";
    const Run err = run(cli() + " check " + f + " 2>&1 >/dev/null");
    ck_assert_int_eq(err.status, 1);
    ck_assert_msg(err.out.rfind(f + ":run.dt_s: missing required key", 0) == 0, "%s", err.out.c_str());
    const Run out = run(cli() + " check " + f + " 2>/dev/null");
    ck_assert_int_eq(out.status, 1);
    ck_assert_str_eq(out.out.c_str(), "");
    ck_assert_int_eq(run(cli() + " frobnicate " + f + " 2>/dev/null").status, 2);
    ck_assert_int_eq(run(cli() + " 2>/dev/null").status, 2);
}
END_TEST

START_TEST(test_parameter_table_commands)
{
    // l1-bound is the firmware's fc_switching_l1_bound, printed exactly (9 digits)
    char want[32];
    std::snprintf(want, sizeof want, "%.9g\n", static_cast<double>(fc_switching_l1_bound(0.05f, 0.6f, 0.01f)));
    const Run b = run(cli() + " l1-bound 0.05 0.6 0.01 2>&1");
    ck_assert_int_eq(b.status, 0);
    ck_assert_str_eq(b.out.c_str(), want);
    const Run bad = run(cli() + " l1-bound 0.05 x 0.01 2>&1");
    ck_assert_int_eq(bad.status, 2);
    ck_assert_msg(bad.out.find("'x' is not a finite number") != std::string::npos, "%s", bad.out.c_str());
    ck_assert_int_eq(run(cli() + " l1-bound 0.05 nan 0.01 2>/dev/null").status, 2);
    ck_assert_int_eq(run(cli() + " l1-bound 0.05 0.6 2>/dev/null").status, 2);
    // preset: one JSON object naming every [controller.*] key; an unknown preset is a usage error
    const Run d = run(cli() + " preset default 2>&1");
    ck_assert_int_eq(d.status, 0);
    ck_assert_msg(d.out.rfind("{\"controller.", 0) == 0 && d.out.find("\"controller.switching.l1_max\": ") != std::string::npos,
                  "%s", d.out.c_str());
    ck_assert_int_eq(run(cli() + " preset paper 2>/dev/null").status, 2);
    // schema: the README's generated tables (their staleness is sitl-scenario-readme's test)
    const Run m = run(cli() + " schema 2>&1");
    ck_assert_int_eq(m.status, 0);
    ck_assert_msg(m.out.find("| `[controller.switching]` `l1_max` | float | > 0 |") != std::string::npos, "%s",
                  m.out.c_str());
}
END_TEST

START_TEST(test_dump_is_json_with_the_topology)
{
    // Parsed by Python's json module, as the tools will.
    const std::string check =
        "import json, sys\n"
        "d = json.load(sys.stdin)\n"
        "assert d['name'] == 'cubic' and d['dt_s'] == 0.01 and d['duration_s'] == 200.0, d\n"
        "assert d['seed'] == 1 and d['n_steps'] == 20000 and d['preset'] == 'default'\n"
        "assert [u['id'] for u in d['uavs']] == list(range(1, 13))\n"
        "assert [u['role'] for u in d['uavs']] == ['leader'] * 8 + ['follower'] * 4\n"
        "assert [u['id'] for u in d['uavs'] if u['hears_target']] == [1, 5]\n"
        "assert sorted(d['uavs'][8]['neighbours']) == [1, 2, 10, 12]\n"
        "assert len(d['edges']) == 34 and d['edges'][0] == [1, 0, 1.0]\n"
        "assert d['bus'] == {'timeout_s': 5.0, 'on_timeout': 'stop'}\n"
        "print('json ok')\n";
    const Run r = run(cli() + " dump sitl/scenarios/cubic.toml | python3 -c \"" + check + "\" 2>&1");
    ck_assert_msg(r.status == 0 && r.out == "json ok\n", "status %d: %s", r.status, r.out.c_str());
    const Run bad = run(cli() + " dump tests/sitl/scenario/bad/assumption2.toml 2>&1");
    ck_assert_int_eq(bad.status, 1);
    ck_assert_msg(bad.out.find(":topology: Assumption 2 violated") != std::string::npos, "%s", bad.out.c_str());
}
END_TEST

Suite* scenario_cli_suite()
{
    Suite* s = suite_create("scenario_cli");
    TCase* tc = tcase_create("cli");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, test_check_ok);
    tcase_add_test(tc, test_check_refused);
    tcase_add_test(tc, test_dump_is_json_with_the_topology);
    tcase_add_test(tc, test_parameter_table_commands);
    suite_add_tcase(s, tc);
    return s;
}
