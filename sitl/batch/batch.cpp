// fcswarm-batch SCENARIO.toml --log OUT.lcmlog [--progress-every N] [--duration S] [--log-every N]
//               [--log-sync] [--key-file PATH] [--threads N]
// fcswarm-batch --runs-from LIST [--duration S] [--log-every N] [--key-file PATH] [--threads N]
//
// --threads N splits each step's controllers and neighbour verifications over N threads
// (each thread owns a fixed set of UAVs: the output is bit-identical for every N).
// --runs-from runs many scenarios in one process, one after the other (a campaign's
// chunk of runs: no process start per run). LIST has one run per line, tab-separated:
//   SCENARIO  SUMMARY  SERIES  DIAGNOSTICS  [LOG]
// (SERIES and LOG may be "-": none). Each run is what `fcswarm-batch SCENARIO --summary
// SUMMARY --series SERIES [--log LOG]` with the common options does, its stderr going to
// DIAGNOSTICS (its stdout, the done line, to /dev/null); after it the process prints
// "run N rc=RC" (N: the run's 0-based index in the list) on its own stdout. Exit status: 0 when every line was run (whatever
// the runs' own codes), 2 for a bad list, 130 when a signal stopped the list.
//
// The plant and every UAV's firmware in one process, no bus, with the same network
// model (fc_netmodel: loss, latency, outages, crashes; ideal: a one-step delay) and the
// same per-step code as the multi-process run (SwarmStep for the plant side, fc_node for
// each UAV). A crashed UAV ([[network.crash]]) computes and sends nothing and its last
// command is held (cmd_held in truth); at its restart step fc_node_restart starts its
// controller again from its sensors. Writes an LCM event log with the channels and
// messages lcm-logger records from the control group of a multi-process run:
//   FCS_RUN_INFO (START), FCS_HELLO and FCS_READY of each UAV, then per step k
//   FCS_TEL and FCS_CMD of each UAV and FCS_TRUTH, then FCS_RUN_INFO (END) and FCS_SHUTDOWN.
// Event timestamps are the messages' simulated utime. --log-every N records the per-step
// messages of every N-th step only (and of the last one), for campaigns whose analysis
// needs no per-step resolution (Monte Carlo); the run itself is unchanged.
//
// Authentication: with a key file ([network] key_file, or --key-file, which overrides it)
// every UAV's node keeps the replay windows and freshness checks of its neighbours'
// messages (fc_node), as the nodes of a multi-process run do; without one it is off (said
// once at start). The batch's nodes hand each other the sender's own bytes in memory, so
// by default they skip the tags themselves (fc_node_set_in_process: two BLAKE2s
// compressions per message sent and per message received, ~70 % of a UAV-step);
// --verify-tags signs and verifies every message as a node process does. The log is the
// same either way (tests/tools/test_run_summary.py, over a crash, losses and reordering).
//
// Exit codes: 0 ok, 2 bad arguments / refused scenario (`file:key: message`),
// 3 plant diverged (the PlantDiverged message), 1 other errors, 130 SIGINT/SIGTERM (after
// the END record `interrupted: signal N`).
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "fc_keyfile.h"
#include "fc_node.h"
#include "fcswarm/scenario.hpp"
#include "fcswarm_command_t.h"
#include "fcswarm_hello_t.h"
#include "fcswarm_ready_t.h"
#include "fcswarm_telemetry_t.h"
#include "run_io.hpp"
#include "run_summary.hpp"
#include "step_pool.hpp"
#include "swarm_step.hpp"

#include "fc_bus.h"

using namespace fcswarm;

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

const char* kUsage =
    "usage: fcswarm-batch SCENARIO.toml [--log OUT.lcmlog] [--summary OUT.json [--series OUT.csv]]\n"
    "                     [--progress-every N] [--duration S] [--log-every N] [--log-sync]\n"
    "                     [--key-file PATH] [--verify-tags] [--threads N]\n"
    "       fcswarm-batch --runs-from LIST [--duration S] [--log-every N] [--key-file PATH] [--threads N]\n"
    "  Runs the plant and every UAV's firmware in one process (no bus) and writes the\n"
    "  LCM log a multi-process run records. --duration overrides the scenario's;\n"
    "  --log-every N records the per-step messages of every N-th step only.\n"
    "  --summary writes a Monte Carlo run's figures (tools/fcswarm/montecarlo.py) computed\n"
    "  from the steps the log records (every --log-every N-th), with or without a log;\n"
    "  --series writes UAV 1's error, position, speed and thrust at those steps as CSV.\n"
    "  At least one of --log and --summary is needed.\n"
    "  --log-sync writes the log from the simulation thread (by default a writer thread\n"
    "  of its own does the file I/O; the bytes are the same).\n"
    "  --key-file: the swarm's key file (default: the scenario's [network] key_file).\n"
    "  --verify-tags: sign and verify every neighbour message (by default the batch's nodes,\n"
    "    which pass each other the senders' own bytes, keep the replay and freshness checks\n"
    "    but skip the tags: the log is identical).\n"
    "  --threads N: split each step's controllers over N threads (output identical; default 1).\n"
    "  --runs-from LIST: many runs in one process (one per line: SCENARIO<TAB>SUMMARY<TAB>SERIES\n"
    "  <TAB>DIAGNOSTICS[<TAB>LOG], '-' for none), printing 'run N rc=RC' after each.\n";

struct Args {
    std::string scenario, log, summary, series, key_file, runs_from;
    long progress_every = 500;
    long threads = 1;
    long log_every = 1;
    bool log_sync = false;
    bool verify_tags = false;
    double duration = -1.0;
};


int parse_args(int argc, char** argv, Args& a)
{
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](const char* name) -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "fcswarm-batch: %s needs a value\n%s", name, kUsage);
                return nullptr;
            }
            return argv[++i];
        };
        if (arg == "--help" || arg == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (arg == "--log") {
            const char* v = value("--log");
            if (!v) return kExitUsage;
            a.log = v;
        } else if (arg == "--progress-every") {
            const char* v = value("--progress-every");
            double d;
            if (!v) return kExitUsage;
            if (!parse_number(v, d) || d < 0 || d != std::floor(d)) {
                std::fprintf(stderr, "fcswarm-batch: --progress-every: '%s' is not a whole number >= 0\n", v);
                return kExitUsage;
            }
            a.progress_every = static_cast<long>(d);
        } else if (arg == "--summary" || arg == "--series") {
            const char* v = value(arg.c_str());
            if (!v) return kExitUsage;
            (arg == "--summary" ? a.summary : a.series) = v;
        } else if (arg == "--key-file") {
            const char* v = value("--key-file");
            if (!v) return kExitUsage;
            a.key_file = v;
        } else if (arg == "--threads") {
            const char* v = value("--threads");
            double d;
            if (!v) return kExitUsage;
            if (!parse_number(v, d) || d < 1 || d > 64 || d != std::floor(d)) {
                std::fprintf(stderr, "fcswarm-batch: --threads: '%s' is not a whole number in 1 .. 64\n", v);
                return kExitUsage;
            }
            a.threads = static_cast<long>(d);
        } else if (arg == "--runs-from") {
            const char* v = value("--runs-from");
            if (!v) return kExitUsage;
            a.runs_from = v;
        } else if (arg == "--log-sync") {
            a.log_sync = true;
        } else if (arg == "--verify-tags") {
            a.verify_tags = true;
        } else if (arg == "--log-every") {
            const char* v = value("--log-every");
            double d;
            if (!v) return kExitUsage;
            if (!parse_number(v, d) || d < 1 || d != std::floor(d)) {
                std::fprintf(stderr, "fcswarm-batch: --log-every: '%s' is not a whole number >= 1\n", v);
                return kExitUsage;
            }
            a.log_every = static_cast<long>(d);
        } else if (arg == "--duration") {
            const char* v = value("--duration");
            if (!v) return kExitUsage;
            if (!parse_number(v, a.duration) || a.duration <= 0) {
                std::fprintf(stderr, "fcswarm-batch: --duration: '%s' is not a positive number of seconds\n", v);
                return kExitUsage;
            }
        } else if (!arg.empty() && arg[0] == '-') {
            std::fprintf(stderr, "fcswarm-batch: unknown option %s\n%s", arg.c_str(), kUsage);
            return kExitUsage;
        } else if (a.scenario.empty()) {
            a.scenario = arg;
        } else {
            std::fprintf(stderr, "fcswarm-batch: unexpected argument %s\n%s", arg.c_str(), kUsage);
            return kExitUsage;
        }
    }
    if (!a.runs_from.empty()) {
        if (!a.scenario.empty() || !a.log.empty() || !a.summary.empty() || !a.series.empty()) {
            std::fprintf(stderr, "fcswarm-batch: --runs-from takes no scenario, --log, --summary or --series "
                                 "(the list names them)\n%s", kUsage);
            return kExitUsage;
        }
        return 0;
    }
    if (a.scenario.empty() || (a.log.empty() && a.summary.empty())) {
        std::fprintf(stderr, "fcswarm-batch: %s\n%s",
                     a.scenario.empty() ? "no scenario given" : "no --log or --summary given", kUsage);
        return kExitUsage;
    }
    if (!a.series.empty() && a.summary.empty()) {
        std::fprintf(stderr, "fcswarm-batch: --series needs --summary\n%s", kUsage);
        return kExitUsage;
    }
    return 0;
}

// Writes text to path whole, or throws naming the path.
void write_text(const std::string& path, const std::string& text)
{
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) throw std::runtime_error("cannot create " + path);
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + path);
}

int run(const Args& args)
{
    Scenario sc;
    try {
        LoadOptions opt = LoadOptions::from_environment();
        if (!args.key_file.empty()) opt.key_file = args.key_file;
        sc = load_scenario(args.scenario, opt);
    } catch (const ScenarioError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitUsage;
    }
    if (args.duration > 0) {  // the run_info record must say how long this run is
        sc.n_steps = static_cast<std::int64_t>(std::llround(args.duration / sc.dt_s));
        sc.duration_s = static_cast<double>(sc.n_steps) * sc.dt_s;
    }
    const std::int64_t n_steps = sc.n_steps;
    const double dt = sc.dt_s;
    SwarmStep ss(sc);
    std::unique_ptr<Plant> plant_ptr;
    try {
        plant_ptr = std::make_unique<Plant>(sc.plant);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "%s: %s\n", args.scenario.c_str(), e.what());
        return kExitUsage;
    }
    Plant& plant = *plant_ptr;
    const std::size_t n = ss.size();

    const std::string& key_file = sc.key_file;
    std::uint8_t master[FC_AUTH_KEY_BYTES] = {0};
    RunInfoMsg ri;
    ss.run_info(FCSWARM_RUN_INFO_T_PHASE_START, "running", 0, ri);
    std::unique_ptr<LogChain> log_chain;  // the log's authentication (run_io.hpp), with a key
    if (!key_file.empty()) {
        char err[512];
        if (fc_keyfile_load(key_file.c_str(), master, err, sizeof err) != 0) {
            std::fprintf(stderr, "fcswarm-batch: %s\n", err);
            return kExitUsage;
        }
        log_chain = std::make_unique<LogChain>(master, ri.toml);
    } else {
        std::fprintf(stderr, "fcswarm-batch: no key file: neighbour messages are neither signed nor verified\n");
    }

    // Each UAV is configured from the same node_config_t a node receives.
    std::vector<fc_node> nodes(n);
    for (std::size_t i = 0; i < n; ++i) {
        fc_config_msg cm;
        fc_controller_params p;
        fc_vec3 p0, q0;
        char err[256];
        ss.config(i, cm);
        if (fc_params_from_msg(&cm.msg, &p, &p0, &q0, nullptr, err, sizeof err) != 0) {
            std::fprintf(stderr, "%s\n", err);
            return kExitError;
        }
        const fc_status st = fc_node_init(&nodes[i], &p, p0, q0);
        if (st != FC_OK) {
            std::fprintf(stderr, "uav %d: configuration refused: %s (%s)\n", ss.id(i), fc_status_name(st),
                         fc_status_field(st));
            return kExitError;
        }
        fc_netmodel net;
        if (fc_netmodel_from_msg(&cm.msg, &net, err, sizeof err) != 0) {
            std::fprintf(stderr, "uav %d: %s\n", ss.id(i), err);
            return kExitError;
        }
        fc_node_set_network(&nodes[i], &net);
        if (!key_file.empty() && fc_node_set_key(&nodes[i], master) != 0) {
            fc_keyfile_wipe(master, sizeof master);
            std::fprintf(stderr, "uav %d: cannot set up authentication with %s\n", ss.id(i), key_file.c_str());
            return kExitError;
        }
        fc_node_set_in_process(&nodes[i], !args.verify_tags);
    }
    fc_keyfile_wipe(master, sizeof master);

    EventLogWriter log(args.log, !args.log_sync);  // args.log empty: no log
    log.authenticate(std::move(log_chain));
    std::unique_ptr<RunSummary> summary;
    if (!args.summary.empty()) {
        std::vector<int> ids;
        std::vector<bool> leader;
        for (const UavConfig& u : sc.plant.uavs) {
            ids.push_back(u.id);
            leader.push_back(u.is_leader);
        }
        summary = std::make_unique<RunSummary>(ids, leader);
    }
    FCS_LOG(log, FC_CH_RUN_INFO, fcswarm_run_info_t, ri.msg(), 0);
    for (std::size_t i = 0; i < n; ++i) {
        fcswarm_hello_t h{};
        h.id = ss.id(i);
        FCS_LOG(log, FC_CH_HELLO, fcswarm_hello_t, &h, 0);
    }
    for (std::size_t i = 0; i < n; ++i) {
        fcswarm_ready_t r{};
        r.id = ss.id(i);
        r.status = FC_OK;
        FCS_LOG(log, FC_CH_READY, fcswarm_ready_t, &r, 0);
    }

    Progress progress(static_cast<int>(args.progress_every), dt);
    progress.start();
    std::vector<fcswarm_neighbour_t> nbr(n);
    std::vector<fcswarm_telemetry_t> tel(n);
    std::vector<fcswarm_command_t> cmd(n);
    std::vector<Eigen::Vector3d> commands(n);
    std::vector<bool> held(n, false);  // crashed UAVs: the plant holds their last command
    std::vector<unsigned char> down(n, 0);     // held, written by the parts in parallel
    std::vector<fc_status> restarted(n, FC_OK);  // fc_node_restart's status at this step
    fcswarm_target_t target{};
    std::vector<fcswarm_sensors_t> sens(n);
    TruthMsg truth;
    std::string status = "ok", word = "ok";
    int code = kExitOk;
    std::int64_t steps = 0;
    const bool any_target = ss.any_hears_target();

    // The parts of a step (--threads): UAV i's controller reads its own sensors and the
    // messages the last steps delivered to it; receiver r's verification and store read
    // neighbour(k) of its senders (in sender order, as one loop over the senders does) and
    // write node r only. So each part owns a fixed set of UAVs, balanced by an estimate
    // of their cost (controller and signing, plus one verification per incoming message),
    // and the run is bit-identical for any number of parts.
    std::vector<std::vector<std::size_t>> senders(n);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t r : ss.receivers(i)) senders[r].push_back(i);
    // Each part steps its UAVs' controllers and then their plant states (Plant::step_uav),
    // and verifies the messages of its receivers, balanced by their count.
    const int n_parts = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(args.threads, n)));
    std::vector<std::vector<std::size_t>> part_uavs(static_cast<std::size_t>(n_parts)),
        part_receivers(static_cast<std::size_t>(n_parts));
    {
        std::vector<double> load(part_receivers.size(), 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            part_uavs[i * part_uavs.size() / n].push_back(i);
            std::size_t best = 0;
            for (std::size_t p = 1; p < load.size(); ++p)
                if (load[p] < load[best]) best = p;
            part_receivers[best].push_back(i);
            load[best] += static_cast<double>(senders[i].size());
        }
    }
    StepPool pool(n_parts);
    std::int64_t k = 0;
    auto compute = [&](int part) {
        for (std::size_t i : part_uavs[static_cast<std::size_t>(part)]) {
            down[i] = ss.down(i, k) ? 1 : 0;
            restarted[i] = FC_OK;
            if (down[i]) continue;  // a crashed flight computer computes and sends nothing
            ss.sensors(plant, i, sens[i]);
            if (k > 0 && fc_net_start_step(&ss.net(), ss.id(i), k) == k) {  // it boots again
                restarted[i] = fc_node_restart(&nodes[i], &sens[i]);
                if (restarted[i] != FC_OK) continue;
            }
            fc_node_compute(&nodes[i], &sens[i], ss.hears_target(i) ? &target : nullptr, &nbr[i], &tel[i],
                            &cmd[i]);
            commands[i] = SwarmStep::command(cmd[i]);
        }
    };
    // neighbour(k) goes to every receiver, whose network model decides whether and at
    // which step it arrives (ideal network: at k + 1)
    // what a part's plant step threw (the first part's is rethrown: the same for any
    // number of parts, as each UAV's computation is)
    std::vector<std::exception_ptr> plant_error(static_cast<std::size_t>(n_parts));
    auto deliver = [&](int part) {
        const std::size_t pi = static_cast<std::size_t>(part);
        try {
            for (std::size_t i : part_uavs[pi]) plant.step_uav(i);
        } catch (...) {
            plant_error[pi] = std::current_exception();
        }
        for (std::size_t r : part_receivers[pi]) {
            const std::int64_t now = fc_node_time_us(&nodes[r], static_cast<std::uint32_t>(k));
            for (std::size_t i : senders[r])
                if (!down[i] && fc_node_verify_neighbour(&nodes[r], &nbr[i], now) == FC_AUTH_OK)
                    fc_node_put_neighbour(&nodes[r], &nbr[i]);
        }
    };

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    for (k = 0; k < n_steps; ++k) {
        if (g_signal) {
            status = "interrupted: signal " + std::to_string(static_cast<int>(g_signal));
            std::fprintf(stderr, "fcswarm-batch: %s\n", status.c_str());
            word = "interrupted";
            code = kExitInterrupted;
            break;
        }
        const bool record = k % args.log_every == 0 || k == n_steps - 1;
        if (any_target) ss.target(plant, target);
        pool.run(compute);
        for (std::size_t i = 0; i < n; ++i) {
            held[i] = down[i] != 0;
            if (held[i]) continue;
            if (restarted[i] != FC_OK) {
                std::fprintf(stderr, "uav %d: restart at step %lld refused: %s (%s)\n", ss.id(i),
                             static_cast<long long>(k), fc_status_name(restarted[i]), fc_status_field(restarted[i]));
                return kExitError;
            }
            if (record) {
                FCS_LOG(log, FC_CH_TEL, fcswarm_telemetry_t, &tel[i], sens[i].utime);
                FCS_LOG(log, FC_CH_CMD, fcswarm_command_t, &cmd[i], sens[i].utime);
            }
        }
        try {
            plant.begin_step(commands);
            for (std::exception_ptr& e : plant_error) e = nullptr;
            pool.run(deliver);  // and the plant's step k
            for (const std::exception_ptr& e : plant_error)
                if (e) std::rethrow_exception(e);
            ss.truth(plant.end_step(), held, truth);
        } catch (const PlantDiverged& e) {
            std::vector<UavTruth> rec;
            for (std::size_t i = 0; i < n; ++i) rec.push_back(plant.truth(i));
            ss.truth(rec, held, truth);
            FCS_LOG(log, FC_CH_TRUTH, fcswarm_truth_t, truth.msg(), truth.head.utime);
            log.tag(static_cast<std::int32_t>(k), truth.head.utime);
            if (summary) summary->add(*truth.msg(), tel.data(), record ? n : 0);
            steps = k + 1;
            std::fprintf(stderr, "%s\n", e.what());
            status = std::string("diverged: ") + e.what();
            word = "diverged";
            code = kExitDiverged;
            break;
        }
        if (record) {
            FCS_LOG(log, FC_CH_TRUTH, fcswarm_truth_t, truth.msg(), truth.head.utime);
            log.tag(static_cast<std::int32_t>(k), truth.head.utime);  // closes the step's records
        }
        if (record && summary) summary->add(*truth.msg(), tel.data(), n);
        steps = k + 1;
        progress.step_done(k);
    }

    const std::int64_t t_end = sim_utime(steps, dt);
    ss.run_info(FCSWARM_RUN_INFO_T_PHASE_END, status, t_end, ri);
    FCS_LOG(log, FC_CH_RUN_INFO, fcswarm_run_info_t, ri.msg(), t_end);
    const fcswarm_shutdown_t sd = SwarmStep::shutdown(t_end, steps, status);
    FCS_LOG(log, FC_CH_SHUTDOWN, fcswarm_shutdown_t, &sd, t_end);
    log.close();
    if (summary) {
        write_text(args.summary, summary->json());
        if (!args.series.empty()) write_text(args.series, summary->series_csv());
    }
    progress.done(word, steps);
    return code;
}

int run_guarded(const Args& args)
{
    try {
        return run(args);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fcswarm-batch: %s\n", e.what());
        return kExitError;
    }
}

// The fields of one --runs-from line (tab-separated), or false.
bool split_tabs(const std::string& line, std::vector<std::string>& out)
{
    out.clear();
    std::size_t at = 0;
    for (;;) {
        const std::size_t tab = line.find('\t', at);
        out.push_back(line.substr(at, tab == std::string::npos ? std::string::npos : tab - at));
        if (tab == std::string::npos) break;
        at = tab + 1;
    }
    for (const std::string& f : out)
        if (f.empty() || f.find('\0') != std::string::npos) return false;
    return out.size() == 4 || out.size() == 5;
}

// --runs-from: every run of the list in this process, its output in its DIAGNOSTICS file.
int run_list(const Args& common)
{
    std::ifstream in(common.runs_from);
    if (!in) {
        std::fprintf(stderr, "fcswarm-batch: cannot read %s\n", common.runs_from.c_str());
        return kExitUsage;
    }
    std::vector<Args> runs;
    std::vector<std::string> diag, f;
    std::string line;
    for (long no = 1; std::getline(in, line); ++no) {
        if (line.empty()) continue;
        if (!split_tabs(line, f)) {
            std::fprintf(stderr, "fcswarm-batch: %s:%ld: expected SCENARIO<TAB>SUMMARY<TAB>SERIES<TAB>DIAGNOSTICS"
                                 "[<TAB>LOG], none empty\n", common.runs_from.c_str(), no);
            return kExitUsage;
        }
        Args a = common;
        a.runs_from.clear();
        a.scenario = f[0];
        a.summary = f[1];
        a.series = f[2] == "-" ? "" : f[2];
        a.log = f.size() == 5 && f[4] != "-" ? f[4] : "";
        a.progress_every = 0;
        runs.push_back(a);
        diag.push_back(f[3]);
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const int saved_out = dup(STDOUT_FILENO), saved_err = dup(STDERR_FILENO);
    if (saved_out < 0 || saved_err < 0) {
        std::fprintf(stderr, "fcswarm-batch: dup: %s\n", std::strerror(errno));
        return kExitError;
    }
    int code = kExitOk;
    for (std::size_t r = 0; r < runs.size(); ++r) {
        int rc;
        const int fd = open(diag[r].c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
            std::fprintf(stderr, "fcswarm-batch: cannot create %s: %s\n", diag[r].c_str(), std::strerror(errno));
            rc = kExitError;
        } else {
            const int null_fd = open("/dev/null", O_WRONLY | O_CLOEXEC);
            dup2(null_fd >= 0 ? null_fd : fd, STDOUT_FILENO);
            dup2(fd, STDERR_FILENO);
            close(fd);
            if (null_fd >= 0) close(null_fd);
            rc = run_guarded(runs[r]);
            std::fflush(stdout);
            std::fflush(stderr);
            dup2(saved_out, STDOUT_FILENO);
            dup2(saved_err, STDERR_FILENO);
        }
        std::printf("run %zu rc=%d\n", r, rc);
        std::fflush(stdout);
        if (g_signal) {  // the run in progress ended with its interrupted record
            code = kExitInterrupted;
            break;
        }
    }
    close(saved_out);
    close(saved_err);
    return code;
}

}  // namespace

int main(int argc, char** argv)
{
    Args args;
    if (const int rc = parse_args(argc, argv, args)) return rc;
    if (!args.runs_from.empty()) return run_list(args);
    return run_guarded(args);
}
