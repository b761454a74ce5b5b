// The lockstep protocol with real processes: fcswarm-plant, one fcswarm-node per UAV and
// fcswarm-logger on a private URL (random port range), tests/sitl/runtime/three*.toml
// (leaders 1 and 2 hear each other and the target, follower 3 hears both; bus timeout 1 s).
#include <chrono>
#include <cstdlib>
#include <csignal>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "runtime_test.h"
#include "runtime_util.hpp"

namespace {

const char* kThree = "tests/sitl/runtime/three.toml";
const char* kThreeHold = "tests/sitl/runtime/three_hold.toml";

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

struct Swarm {
    std::string dir, url, log;
    rt::Proc logger, plant;
    std::map<int, rt::Proc> nodes;
};

// Logger first (and subscribed), then the nodes, then the plant.
Swarm start(const std::string& scenario, const std::vector<int>& ids, const std::vector<std::string>& plant_extra)
{
    Swarm s;
    s.dir = rt::temp_dir();
    s.url = rt::private_url();
    s.log = s.dir + "/run.lcmlog";
    s.logger = rt::spawn({rt::bin("fcswarm-logger"), "-f", "-l", s.url, s.log}, s.dir, "logger");
    ck_assert(s.logger.pid > 0);
    for (int i = 0; i < 500 && s.logger.stderr_text().find("recording") == std::string::npos; ++i) sleep_s(0.01);
    for (int id : ids) {
        s.nodes[id] = rt::spawn({rt::bin("fcswarm-node"), "--id", std::to_string(id), "--bus", s.url}, s.dir,
                                "node" + std::to_string(id));
        ck_assert(s.nodes[id].pid > 0);
    }
    std::vector<std::string> argv = {rt::bin("fcswarm-plant"), scenario, "--bus", s.url};
    argv.insert(argv.end(), plant_extra.begin(), plant_extra.end());
    s.plant = rt::spawn(argv, s.dir, "plant");
    ck_assert(s.plant.pid > 0);
    return s;
}

int stop_logger(Swarm& s)
{
    sleep_s(0.2);  // the last messages are on their way
    rt::kill_proc(s.logger, SIGINT);
    return rt::wait_exit(s.logger, 10.0);
}

// "... of step N ..." -> N
int step_in(const std::string& text, const std::string& prefix)
{
    const std::size_t at = text.find(prefix);
    if (at == std::string::npos) return -1;
    return std::atoi(text.c_str() + at + prefix.size());
}

// What a process started without --run-key-fd says once (sitl/common/fc_runkey.h).
std::string no_run_key_line(const char* who)
{
    return std::string(who) + ": no run key (--run-key-fd): the SITL's own traffic is not authenticated\n";
}

}  // namespace

START_TEST(plant_and_three_nodes_run_to_the_end_bit_identical_to_batch)
{
    Swarm s = start(kThree, {1, 2, 3}, {"--progress-every", "50"});
    const int prc = rt::wait_exit(s.plant, 30.0);
    ck_assert_msg(prc == 0, "plant exit %d: %s", prc, s.plant.stderr_text().c_str());
    const std::string out = s.plant.stdout_text();
    ck_assert_msg(out.find("progress step=50 t=0.50 rtf=") != std::string::npos, "%s", out.c_str());
    ck_assert_msg(out.find("done status=ok steps=100 t=1.00 wall=") != std::string::npos, "%s", out.c_str());
    for (auto& n : s.nodes) {
        const int rc = rt::wait_exit(n.second, 10.0);
        ck_assert_msg(rc == 0, "node %d exit %d: %s", n.first, rc, n.second.stderr_text().c_str());
    }
    ck_assert_int_eq(stop_logger(s), 0);

    const rt::LogSummary m = rt::read_log(s.log);
    ck_assert_int_eq(static_cast<int>(m.truth_payload.size()), 100);
    ck_assert_int_eq(static_cast<int>(m.telemetry.size()), 300);
    ck_assert_int_eq(static_cast<int>(m.command.size()), 300);
    ck_assert_int_eq(m.channels.at("FCS_TRUTH"), 100);
    ck_assert(m.channels.at("FCS_HELLO") >= 3);
    ck_assert_int_eq(m.channels.at("FCS_READY"), 3);
    ck_assert_int_eq(m.channels.at("FCS_SHUTDOWN"), 1);
    ck_assert_int_eq(static_cast<int>(m.run_info.size()), 2);
    ck_assert_str_eq(m.run_info[1].second.c_str(), "ok");
    ck_assert(m.start_toml == rt::read_file(kThree));

    // the same scenario in one process: the same truth, byte for byte
    const std::string blog = s.dir + "/batch.lcmlog";
    rt::Proc b = rt::spawn({rt::bin("fcswarm-batch"), kThree, "--log", blog}, s.dir, "batch");
    ck_assert_int_eq(rt::wait_exit(b, 30.0), 0);
    const rt::LogSummary bl = rt::read_log(blog);
    ck_assert(bl.truth_payload == m.truth_payload);
}
END_TEST

START_TEST(a_killed_node_stops_the_plant_with_exit_4_naming_it_and_the_step)
{
    // paced at real time so that the kill lands mid-run
    Swarm s = start(kThree, {1, 2, 3}, {"--max-rtf", "1", "--duration", "4"});
    sleep_s(0.8);
    rt::kill_proc(s.nodes[2], SIGKILL);
    const int prc = rt::wait_exit(s.plant, 20.0);
    const std::string err = s.plant.stderr_text();
    ck_assert_msg(prc == 4, "plant exit %d: %s", prc, err.c_str());
    const int k = step_in(err, "timeout after 1.0 s waiting for command of step ");
    ck_assert_msg(k > 0 && k < 400, "%s", err.c_str());
    const std::string expect =
        "timeout after 1.0 s waiting for command of step " + std::to_string(k) + " from UAV 2\n";
    ck_assert_msg(err == no_run_key_line("fcswarm-plant") + expect, "stderr: '%s'", err.c_str());
    ck_assert_msg(s.plant.stdout_text().find("done status=timeout steps=" + std::to_string(k)) != std::string::npos,
                  "%s", s.plant.stdout_text().c_str());
    // the others leave on the shutdown
    ck_assert_int_eq(rt::wait_exit(s.nodes[1], 10.0), 0);
    ck_assert_int_eq(rt::wait_exit(s.nodes[3], 10.0), 0);
    ck_assert_int_eq(rt::wait_exit(s.nodes[2], 1.0), 128 + SIGKILL);
    ck_assert_int_eq(stop_logger(s), 0);
    const rt::LogSummary m = rt::read_log(s.log);
    ck_assert_int_eq(static_cast<int>(m.truth_payload.size()), k);  // steps 0 .. k-1 were taken
    ck_assert_int_eq(static_cast<int>(m.run_info.size()), 2);
    ck_assert_msg(m.run_info[1].second == "timeout: " + expect.substr(0, expect.size() - 1), "%s",
                  m.run_info[1].second.c_str());
}
END_TEST

START_TEST(with_hold_a_killed_leader_is_held_and_the_run_goes_on)
{
    Swarm s = start(kThreeHold, {1, 2, 3}, {"--max-rtf", "4"});
    sleep_s(0.6);
    rt::kill_proc(s.nodes[2], SIGKILL);
    const int prc = rt::wait_exit(s.plant, 30.0);
    const std::string err = s.plant.stderr_text();
    ck_assert_msg(prc == 0, "plant exit %d: %s", prc, err.c_str());
    const int k = step_in(err, "timeout after 1.0 s waiting for command of step ");
    ck_assert_msg(k > 0 && k < 600, "%s", err.c_str());
    ck_assert_msg(err.find("from UAV 2; holding their last command (on_timeout = hold)") != std::string::npos, "%s",
                  err.c_str());
    // the UAVs that hear 2 went on without it
    for (int id : {1, 3}) {
        ck_assert_int_eq(rt::wait_exit(s.nodes[id], 10.0), 0);
        ck_assert_msg(s.nodes[id].stderr_text().find("from neighbour 2 after 0.5 s; going on without it") !=
                          std::string::npos,
                      "node %d: %s", id, s.nodes[id].stderr_text().c_str());
    }
    rt::wait_exit(s.nodes[2], 1.0);
    ck_assert_int_eq(stop_logger(s), 0);
    const rt::LogSummary m = rt::read_log(s.log);
    ck_assert_int_eq(static_cast<int>(m.truth_payload.size()), 600);
    const std::string held = "ok; held " + std::to_string(600 - k) + " commands (UAV 2: " + std::to_string(600 - k) +
                             " from step " + std::to_string(k) + "); never came back: UAV 2";
    ck_assert_msg(m.run_info.back().second == held, "'%s' != '%s'", m.run_info.back().second.c_str(), held.c_str());
    ck_assert_int_eq(static_cast<int>(m.truth_held_ids.size()), 600 - k);
    ck_assert(m.truth_held_ids.begin()->first == k);
    ck_assert(m.truth_held_ids.at(k) == std::vector<int32_t>{2});
}
END_TEST

START_TEST(a_missing_node_is_named_at_start_up)
{
    Swarm s = start(kThree, {1, 2}, {"--startup-timeout", "1"});
    const int prc = rt::wait_exit(s.plant, 20.0);
    const std::string err = s.plant.stderr_text();
    ck_assert_msg(prc == 4, "plant exit %d: %s", prc, err.c_str());
    const std::string want = no_run_key_line("fcswarm-plant") + "timeout after 1.0 s waiting for hello from UAV 3\n";
    ck_assert_str_eq(err.c_str(), want.c_str());
    ck_assert_int_eq(rt::wait_exit(s.nodes[1], 10.0), 0);  // told to shut down
    ck_assert_int_eq(rt::wait_exit(s.nodes[2], 10.0), 0);
    ck_assert_int_eq(stop_logger(s), 0);
    const rt::LogSummary m = rt::read_log(s.log);
    ck_assert_int_eq(static_cast<int>(m.run_info.size()), 2);
    ck_assert_str_eq(m.run_info[1].second.c_str(), "timeout: timeout after 1.0 s waiting for hello from UAV 3");
}
END_TEST

START_TEST(an_interrupted_plant_writes_the_end_record_and_releases_the_nodes)
{
    Swarm s = start(kThreeHold, {1, 2, 3}, {"--max-rtf", "1"});
    sleep_s(0.8);
    rt::kill_proc(s.plant, SIGTERM);
    const int prc = rt::wait_exit(s.plant, 10.0);
    ck_assert_msg(prc == 130, "plant exit %d: %s", prc, s.plant.stderr_text().c_str());
    for (int id : {1, 2, 3}) ck_assert_int_eq(rt::wait_exit(s.nodes[id], 10.0), 0);
    ck_assert_int_eq(stop_logger(s), 0);
    const rt::LogSummary m = rt::read_log(s.log);
    ck_assert_int_eq(static_cast<int>(m.run_info.size()), 2);
    ck_assert_str_eq(m.run_info[1].second.c_str(), "interrupted: signal 15");
}
END_TEST

START_TEST(nodes_time_out_without_a_plant)
{
    const std::string dir = rt::temp_dir(), url = rt::private_url();
    rt::Proc n = rt::spawn({rt::bin("fcswarm-node"), "--id", "1", "--bus", url, "--timeout", "0.5"}, dir, "node");
    ck_assert_int_eq(rt::wait_exit(n, 10.0), 4);
    const std::string nerr = n.stderr_text();
    const std::string nwant = no_run_key_line("fcswarm-node") +
                              "uav 1: no key file: neighbour messages are neither signed nor verified\n"
                              "uav 1: timeout after 0.5 s waiting for its configuration from the plant\n";
    ck_assert_str_eq(nerr.c_str(), nwant.c_str());

    // a plant that dies mid-run: the nodes give up after 2 timeout_s + 1 s, naming the step
    Swarm s = start(kThreeHold, {1, 2, 3}, {"--max-rtf", "1"});
    sleep_s(0.8);
    rt::kill_proc(s.plant, SIGKILL);
    rt::wait_exit(s.plant, 5.0);
    for (int id : {1, 2, 3}) {
        ck_assert_int_eq(rt::wait_exit(s.nodes[id], 10.0), 4);
        const std::string e = s.nodes[id].stderr_text();
        const std::string pre = "uav " + std::to_string(id) + ": timeout after 3.0 s waiting for sensors";
        ck_assert_msg(e.find(pre) != std::string::npos && step_in(e, " of step ") > 0, "%s", e.c_str());
    }
    stop_logger(s);
}
END_TEST

START_TEST(plant_refuses_bad_arguments)
{
    const std::string dir = rt::temp_dir();
    rt::Proc p = rt::spawn({rt::bin("fcswarm-plant"), kThree, "--bus", "udpm://10.0.0.1:7667"}, dir, "badurl");
    ck_assert_int_eq(rt::wait_exit(p, 10.0), 2);
    ck_assert_msg(p.stderr_text().find("not a multicast group") != std::string::npos, "%s", p.stderr_text().c_str());
    rt::Proc q = rt::spawn({rt::bin("fcswarm-plant"), "no/such.toml", "--bus", rt::private_url()}, dir, "nofile");
    ck_assert_int_eq(rt::wait_exit(q, 10.0), 2);
    ck_assert_msg(q.stderr_text().rfind("no/such.toml", 0) == 0, "%s", q.stderr_text().c_str());
    rt::Proc r = rt::spawn({rt::bin("fcswarm-node"), "--id", "65536", "--bus", rt::private_url()}, dir, "badid");
    ck_assert_int_eq(rt::wait_exit(r, 10.0), 2);
}
END_TEST

Suite* protocol_suite(void)
{
    Suite* s = suite_create("protocol");
    TCase* tc = tcase_create("processes");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, plant_and_three_nodes_run_to_the_end_bit_identical_to_batch);
    tcase_add_test(tc, a_killed_node_stops_the_plant_with_exit_4_naming_it_and_the_step);
    tcase_add_test(tc, with_hold_a_killed_leader_is_held_and_the_run_goes_on);
    tcase_add_test(tc, a_missing_node_is_named_at_start_up);
    tcase_add_test(tc, an_interrupted_plant_writes_the_end_record_and_releases_the_nodes);
    tcase_add_test(tc, nodes_time_out_without_a_plant);
    tcase_add_test(tc, plant_refuses_bad_arguments);
    suite_add_tcase(s, tc);
    return s;
}
