// Helpers of the process tests: spawning the runtime's binaries, reading an LCM log.
#ifndef RUNTIME_UTIL_HPP
#define RUNTIME_UTIL_HPP

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

namespace rt {

// $FCSWARM_SITL_BIN/name (default build/host/sitl/name).
std::string bin(const std::string& name);
// A fresh directory under /tmp for one test.
std::string temp_dir();
std::string read_file(const std::string& path);

// A child process with stdout and stderr redirected to files.
struct Proc {
    pid_t pid = -1;
    std::string out, err;  // paths
    std::string stdout_text() const { return read_file(out); }
    std::string stderr_text() const { return read_file(err); }
};
Proc spawn(const std::vector<std::string>& argv, const std::string& dir, const std::string& tag);
// Waits at most timeout_s; returns the exit code, 128 + signal if killed by one, or -1
// after killing a process that did not end in time.
int wait_exit(Proc& p, double timeout_s);
void kill_proc(const Proc& p, int sig);

// A base URL on a port range no other test run uses (random, FC_BUS_SPAN-aligned).
std::string private_url();

// What a log holds, decoded by fingerprint.
struct LogSummary {
    bool ok = false;
    std::map<std::string, int> channels;             // channel -> events
    std::vector<std::int32_t> truth_steps;           // in log order
    std::map<std::int32_t, std::vector<std::uint8_t>> truth_payload;  // step -> bytes
    std::map<std::int32_t, std::vector<std::int32_t>> truth_held_ids; // step -> ids with cmd_held
    std::set<std::pair<std::int32_t, std::int32_t>> telemetry, command; // (step, id)
    std::vector<std::pair<int, std::string>> run_info;                // (phase, status)
    int truth_n = -1;                                                 // UAVs per truth record
    std::string start_toml;
};
LogSummary read_log(const std::string& path);

}  // namespace rt

#endif
