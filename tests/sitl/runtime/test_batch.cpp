// fcswarm-batch: the shared step logic in one process, and the log it writes.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <thread>
#include <cstdio>
#include <fstream>
#include <string>

#include "runtime_test.h"
#include "runtime_util.hpp"

namespace {

const char* kThree = "tests/sitl/runtime/three.toml";

struct BatchRun {
    int rc;
    std::string out, err, log;
};

BatchRun run_batch(const std::string& scenario, const std::vector<std::string>& extra = {})
{
    const std::string dir = rt::temp_dir();
    BatchRun r;
    r.log = dir + "/run.lcmlog";
    std::vector<std::string> argv = {rt::bin("fcswarm-batch"), scenario, "--log", r.log};
    argv.insert(argv.end(), extra.begin(), extra.end());
    rt::Proc p = rt::spawn(argv, dir, "batch");
    ck_assert_msg(p.pid > 0, "cannot start %s", argv[0].c_str());
    r.rc = rt::wait_exit(p, 120.0);
    r.out = p.stdout_text();
    r.err = p.stderr_text();
    return r;
}

// One truth per step 0..steps-1, one telemetry and one command per UAV per step.
void check_complete(const rt::LogSummary& s, int steps, int n_uavs)
{
    ck_assert(s.ok);
    ck_assert_int_eq(static_cast<int>(s.truth_steps.size()), steps);
    for (int k = 0; k < steps; ++k) ck_assert_int_eq(s.truth_steps[static_cast<std::size_t>(k)], k);
    ck_assert_int_eq(s.truth_n, n_uavs);
    ck_assert_int_eq(static_cast<int>(s.telemetry.size()), steps * n_uavs);
    ck_assert_int_eq(static_cast<int>(s.command.size()), steps * n_uavs);
    for (int k = 0; k < steps; ++k)
        for (int id = 1; id <= n_uavs; ++id) {
            ck_assert_msg(s.telemetry.count({k, id}), "no telemetry of UAV %d at step %d", id, k);
            ck_assert_msg(s.command.count({k, id}), "no command of UAV %d at step %d", id, k);
        }
}

}  // namespace

START_TEST(batch_log_has_every_record_on_the_multi_process_channels)
{
    const BatchRun r = run_batch(kThree);
    ck_assert_msg(r.rc == 0, "exit %d: %s", r.rc, r.err.c_str());
    ck_assert_msg(r.out.find("done status=ok steps=100 t=1.00 wall=") != std::string::npos, "%s", r.out.c_str());
    const rt::LogSummary s = rt::read_log(r.log);
    check_complete(s, 100, 3);
    // the control-group channels, with the counts a multi-process logger records
    ck_assert_int_eq(s.channels.at("FCS_TRUTH"), 100);
    ck_assert_int_eq(s.channels.at("FCS_TEL"), 300);
    ck_assert_int_eq(s.channels.at("FCS_CMD"), 300);
    ck_assert_int_eq(s.channels.at("FCS_HELLO"), 3);
    ck_assert_int_eq(s.channels.at("FCS_READY"), 3);
    ck_assert_int_eq(s.channels.at("FCS_SHUTDOWN"), 1);
    ck_assert_int_eq(s.channels.at("FCS_RUN_INFO"), 2);
    ck_assert_int_eq(static_cast<int>(s.channels.size()), 7);
    ck_assert_int_eq(static_cast<int>(s.run_info.size()), 2);
    ck_assert_int_eq(s.run_info[0].first, 0);
    ck_assert_str_eq(s.run_info[0].second.c_str(), "running");
    ck_assert_int_eq(s.run_info[1].first, 1);
    ck_assert_str_eq(s.run_info[1].second.c_str(), "ok");
    ck_assert(s.start_toml == rt::read_file(kThree));
}
END_TEST

START_TEST(batch_cubic_two_seconds)
{
    const BatchRun r = run_batch("sitl/scenarios/cubic.toml", {"--duration", "2", "--progress-every", "100"});
    ck_assert_msg(r.rc == 0, "exit %d: %s", r.rc, r.err.c_str());
    ck_assert_msg(r.out.find("progress step=100 t=1.00 rtf=") != std::string::npos, "%s", r.out.c_str());
    ck_assert_msg(r.out.find("done status=ok steps=200 t=2.00") != std::string::npos, "%s", r.out.c_str());
    check_complete(rt::read_log(r.log), 200, 12);
}
END_TEST

START_TEST(batch_is_deterministic)
{
    const BatchRun a = run_batch(kThree), b = run_batch(kThree);
    ck_assert_int_eq(a.rc, 0);
    ck_assert_int_eq(b.rc, 0);
    const rt::LogSummary la = rt::read_log(a.log), lb = rt::read_log(b.log);
    ck_assert(la.truth_payload == lb.truth_payload);
    ck_assert(!la.truth_payload.empty());
}
END_TEST

START_TEST(batch_literal_preset_diverges_and_says_so)
{
    const BatchRun r = run_batch("sitl/scenarios/cubic_literal.toml");
    ck_assert_msg(r.rc == 3, "exit %d: %s", r.rc, r.err.c_str());
    ck_assert_msg(r.err.find("plant diverged: uav ") != std::string::npos, "%s", r.err.c_str());
    ck_assert_msg(r.err.find("theta") != std::string::npos, "%s", r.err.c_str());
    int steps = 0;
    double t = 0;
    const std::size_t at = r.out.find("done status=diverged steps=");
    ck_assert_msg(at != std::string::npos, "%s", r.out.c_str());
    ck_assert_int_eq(std::sscanf(r.out.c_str() + at, "done status=diverged steps=%d t=%lf", &steps, &t), 2);
    // 7.87 s since issue 8 (continuous ATAN2 bank, own sin/cos and power); 6.72 s before
    ck_assert_msg(t > 6.0 && t < 9.0, "diverged at t = %.2f s (reference: ~7.9 s)", t);
    const rt::LogSummary s = rt::read_log(r.log);
    // every step taken has its truth, the last valid state included; the END record says how it ended
    ck_assert_int_eq(static_cast<int>(s.truth_steps.size()), steps);
    ck_assert_int_eq(static_cast<int>(s.run_info.size()), 2);
    ck_assert_int_eq(s.run_info[1].first, 1);
    ck_assert_msg(s.run_info[1].second.rfind("diverged: plant diverged: uav ", 0) == 0, "%s",
                  s.run_info[1].second.c_str());
}
END_TEST

START_TEST(batch_refuses_a_bad_scenario_with_file_key_message)
{
    const std::string dir = rt::temp_dir(), bad = dir + "/bad.toml";
    std::string text = rt::read_file(kThree);
    const std::string from = "role = \"follower\"";
    text.replace(text.find(from), from.size(), "role = \"boss\"");
    std::ofstream(bad) << text;
    const BatchRun r = run_batch(bad);
    ck_assert_int_eq(r.rc, 2);
    ck_assert_msg(r.err.rfind(bad + ":", 0) == 0 && r.err.find("role") != std::string::npos, "%s", r.err.c_str());
    ck_assert_int_eq(std::count(r.err.begin(), r.err.end(), '\n'), 1);  // one line

    rt::Proc p = rt::spawn({rt::bin("fcswarm-batch"), kThree}, dir, "nolog");  // no --log
    ck_assert_int_eq(rt::wait_exit(p, 10.0), 2);
}
END_TEST

START_TEST(an_interrupted_batch_writes_the_end_record)
{
    const std::string dir = rt::temp_dir(), log = dir + "/run.lcmlog";
    rt::Proc p = rt::spawn({rt::bin("fcswarm-batch"), "sitl/scenarios/cubic.toml", "--log", log,
                            "--progress-every", "100"},
                           dir, "batch");
    for (int i = 0; i < 1000 && p.stdout_text().find("progress") == std::string::npos; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    rt::kill_proc(p, SIGINT);
    ck_assert_int_eq(rt::wait_exit(p, 30.0), 130);
    const rt::LogSummary s = rt::read_log(log);
    ck_assert(!s.truth_steps.empty());
    ck_assert_int_eq(static_cast<int>(s.run_info.size()), 2);
    ck_assert_str_eq(s.run_info[1].second.c_str(), "interrupted: signal 2");
}
END_TEST

Suite* batch_suite(void)
{
    Suite* s = suite_create("batch");
    TCase* tc = tcase_create("batch");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, batch_log_has_every_record_on_the_multi_process_channels);
    tcase_add_test(tc, batch_cubic_two_seconds);
    tcase_add_test(tc, batch_is_deterministic);
    tcase_add_test(tc, batch_literal_preset_diverges_and_says_so);
    tcase_add_test(tc, batch_refuses_a_bad_scenario_with_file_key_message);
    tcase_add_test(tc, an_interrupted_batch_writes_the_end_record);
    suite_add_tcase(s, tc);
    return s;
}
