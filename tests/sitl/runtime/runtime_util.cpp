// Helpers of the process tests (runtime_util.hpp).
#include "runtime_util.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lcm/eventlog.h>

#include "fcswarm_command_t.h"
#include "fcswarm_run_info_t.h"
#include "fcswarm_telemetry_t.h"
#include "fcswarm_truth_t.h"

extern char** environ;

namespace rt {

std::string bin(const std::string& name)
{
    const char* d = std::getenv("FCSWARM_SITL_BIN");
    return std::string(d && *d ? d : "build/host/sitl") + "/" + name;
}

std::string temp_dir()
{
    char tmpl[] = "/tmp/fcswarm-rt-XXXXXX";
    const char* d = mkdtemp(tmpl);
    return d ? d : "/tmp";
}

std::string read_file(const std::string& path)
{
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

Proc spawn(const std::vector<std::string>& argv, const std::string& dir, const std::string& tag)
{
    Proc p;
    p.out = dir + "/" + tag + ".out";
    p.err = dir + "/" + tag + ".err";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&p.pid, args[0], &fa, nullptr, args.data(), environ) != 0) p.pid = -1;
    posix_spawn_file_actions_destroy(&fa);
    return p;
}

int wait_exit(Proc& p, double timeout_s)
{
    if (p.pid <= 0) return -1;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
        int st = 0;
        const pid_t r = waitpid(p.pid, &st, WNOHANG);
        if (r == p.pid) {
            p.pid = -1;
            if (WIFEXITED(st)) return WEXITSTATUS(st);
            if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
            return -1;
        }
        if (std::chrono::steady_clock::now() >= end) {
            kill(p.pid, SIGKILL);
            waitpid(p.pid, &st, 0);
            p.pid = -1;
            return -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

void kill_proc(const Proc& p, int sig)
{
    if (p.pid > 0) kill(p.pid, sig);
}

std::string private_url()
{
    std::random_device rd;
    std::mt19937 g(rd() ^ static_cast<unsigned>(getpid()));
    // 20480 .. 63488, aligned to the 1024 ports a run occupies
    const int port = 1024 * std::uniform_int_distribution<int>(20, 62)(g);
    return "udpm://239.255.76." + std::to_string(std::uniform_int_distribution<int>(100, 200)(g)) + ":" +
           std::to_string(port) + "?ttl=0";
}

namespace {
std::int64_t fingerprint(const void* data)
{
    const unsigned char* b = static_cast<const unsigned char*>(data);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | b[i];
    return static_cast<std::int64_t>(v);
}
}  // namespace

LogSummary read_log(const std::string& path)
{
    LogSummary s;
    lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
    if (!log) return s;
    s.ok = true;
    const std::int64_t h_truth = __fcswarm_truth_t_get_hash(), h_tel = __fcswarm_telemetry_t_get_hash(),
                       h_cmd = __fcswarm_command_t_get_hash(), h_ri = __fcswarm_run_info_t_get_hash();
    for (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log); ev;
         ev = lcm_eventlog_read_next_event(log)) {
        s.channels[std::string(ev->channel, static_cast<std::size_t>(ev->channellen))]++;
        if (ev->datalen >= 8) {
            const std::int64_t fp = fingerprint(ev->data);
            if (fp == h_truth) {
                fcswarm_truth_t m{};
                if (fcswarm_truth_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                    s.truth_steps.push_back(m.step);
                    const auto* b = static_cast<const std::uint8_t*>(ev->data);
                    s.truth_payload[m.step].assign(b, b + ev->datalen);
                    s.truth_n = m.n;
                    for (int i = 0; i < m.n; ++i)
                        if (m.uav[i].cmd_held) s.truth_held_ids[m.step].push_back(m.uav[i].id);
                    fcswarm_truth_t_decode_cleanup(&m);
                }
            } else if (fp == h_tel) {
                fcswarm_telemetry_t m{};
                if (fcswarm_telemetry_t_decode(ev->data, 0, ev->datalen, &m) >= 0) s.telemetry.insert({m.step, m.id});
            } else if (fp == h_cmd) {
                fcswarm_command_t m{};
                if (fcswarm_command_t_decode(ev->data, 0, ev->datalen, &m) >= 0) s.command.insert({m.step, m.id});
            } else if (fp == h_ri) {
                fcswarm_run_info_t m{};
                if (fcswarm_run_info_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                    s.run_info.push_back({m.phase, m.status ? m.status : ""});
                    if (m.phase == FCSWARM_RUN_INFO_T_PHASE_START && m.scenario_toml) s.start_toml = m.scenario_toml;
                    fcswarm_run_info_t_decode_cleanup(&m);
                }
            }
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    return s;
}

}  // namespace rt
