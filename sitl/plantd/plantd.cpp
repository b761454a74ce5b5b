// fcswarm-plant SCENARIO.toml --bus URL [--progress-every N] [--duration S]
//               [--startup-timeout S] [--max-rtf R] [--single-group] [--print-layout]
//
// The plant process of a multi-process run (sitl/common/PROTOCOL.md): loads the scenario,
// waits for every UAV process's hello, sends each its node_config_t, waits for every
// ready, publishes run_info START, then drives the lockstep: sensors(k) (and target(k))
// to each UAV's inbound group, wait for every command(k), step the plant, publish
// truth(k) on the control group. At the end (and on every error after start-up that can
// still write it) run_info END with the status, then shutdown so the nodes exit 0.
//
// [[network.crash]]: `event crash|restart uav=ID step=K t=T` on stdout (the launcher kills
// and restarts the node), the crashed UAV's last command held, the new process joined
// through hello -> config (start_step) -> ready; a hello during the run is a rejoin. With
// --log the plant writes the log and re-sends sensors until it has every command and
// telemetry (lost datagrams); --realtime drops the lockstep (PROTOCOL.md, "Real time").
//
// stdout: `progress step=N t=T rtf=R` every N steps, `done status=WORD steps=N t=T wall=W`.
// Exit codes: 0 ok; 2 bad arguments or refused scenario (`file:key: message` on stderr);
// 3 plant diverged (the PlantDiverged message); 4 timeout (`timeout after 5.0 s waiting
// for command of step 1234 from UAV 3, 7`); 1 other errors; 130 interrupted.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <sys/select.h>

#include <lcm/lcm.h>

#include "fc_bus.h"
#include "fc_keyfile.h"
#include "fc_msgmap.h"
#include "fc_rx.h"
#include "fc_udpm.h"
#include "fc_runkey.h"
#include "fcswarm/scenario.hpp"
#include "fcswarm_command_t.h"
#include "fcswarm_hello_t.h"
#include "fcswarm_node_config_t.h"
#include "fcswarm_ready_t.h"
#include "fcswarm_sensors_t.h"
#include "fcswarm_shutdown_t.h"
#include "fcswarm_target_t.h"
#include "fcswarm_telemetry_t.h"
#include "fcswarm_truth_t.h"
#include "run_io.hpp"
#include "swarm_step.hpp"

using namespace fcswarm;

namespace {

volatile std::sig_atomic_t g_signal = 0;
constexpr int kShutdownRepeats = 5;
extern "C" void on_signal(int sig) { g_signal = sig; }

double now_s()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const char* kUsage =
    "usage: fcswarm-plant SCENARIO.toml --bus URL [--progress-every N] [--duration S]\n"
    "                     [--startup-timeout S] [--max-rtf R] [--single-group] [--print-layout]\n"
    "                     [--log FILE] [--realtime] [--run-key-fd N]\n"
    "  The plant process of a multi-process run; URL: udpm://GROUP:PORT[?options], the\n"
    "  base URL (sitl/common/PROTOCOL.md). Start lcm-logger on URL and one fcswarm-node per\n"
    "  UAV with the same URL. --duration overrides the scenario's; --startup-timeout is the\n"
    "  wait for hello/ready (default max(10 s, bus.timeout_s)); --max-rtf paces the run to\n"
    "  at most R times real time (1: real time); --single-group puts every\n"
    "  class on URL itself (benchmark comparison); --print-layout prints the groups as JSON\n"
    "  and exits. --log FILE: the plant writes the run's log itself (the records a batch\n"
    "  writes), waiting for every telemetry too, so that no lost datagram is missing from it\n"
    "  (fcswarm run --kernel-loss); then no logger is needed. --realtime: no lockstep; step k\n"
    "  starts at k dt / R of wall clock (R = --max-rtf, default 1), the plant applies the\n"
    "  newest command it has and counts the late and the missing ones. --run-key-fd N: read\n"
    "  the run's 32-byte key from descriptor N (and close it): every datagram but the\n"
    "  neighbour messages tagged and checked (sitl/common/fc_runkey.h).\n";

struct Args {
    std::string scenario, bus, log;
    long progress_every = 500;
    double duration = -1.0, startup_timeout = -1.0, max_rtf = -1.0;
    bool single = false, print_layout = false, realtime = false;
};


int parse_args(int argc, char** argv, Args& a)
{
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](const char* name) -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "fcswarm-plant: %s needs a value\n%s", name, kUsage);
                return nullptr;
            }
            return argv[++i];
        };
        double d = 0.0;
        if (arg == "--help" || arg == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (arg == "--bus") {
            const char* v = value("--bus");
            if (!v) return kExitUsage;
            a.bus = v;
        } else if (arg == "--progress-every") {
            const char* v = value("--progress-every");
            if (!v) return kExitUsage;
            if (!parse_number(v, d) || d < 0 || d != std::floor(d)) {
                std::fprintf(stderr, "fcswarm-plant: --progress-every: '%s' is not a whole number >= 0\n", v);
                return kExitUsage;
            }
            a.progress_every = static_cast<long>(d);
        } else if (arg == "--duration" || arg == "--startup-timeout" || arg == "--max-rtf") {
            const char* v = value(arg.c_str());
            if (!v) return kExitUsage;
            if (!parse_number(v, d) || d <= 0) {
                std::fprintf(stderr, "fcswarm-plant: %s: '%s' is not a positive number of seconds\n", arg.c_str(), v);
                return kExitUsage;
            }
            (arg == "--duration" ? a.duration : arg == "--max-rtf" ? a.max_rtf : a.startup_timeout) = d;
        } else if (arg == "--log") {
            const char* v = value("--log");
            if (!v) return kExitUsage;
            a.log = v;
        } else if (arg == "--run-key-fd") {
            const char* v = value("--run-key-fd");
            if (!v) return kExitUsage;
            char err[256];
            if (fc_runkey_read_fd(fc_runkey_fd_arg(v), err, sizeof err) != 0) {
                std::fprintf(stderr, "fcswarm-plant: %s\n", err);
                return kExitUsage;
            }
        } else if (arg == "--realtime") {
            a.realtime = true;
        } else if (arg == "--single-group") {
            a.single = true;
        } else if (arg == "--print-layout") {
            a.print_layout = true;
        } else if (!arg.empty() && arg[0] == '-') {
            std::fprintf(stderr, "fcswarm-plant: unknown option %s\n%s", arg.c_str(), kUsage);
            return kExitUsage;
        } else if (a.scenario.empty()) {
            a.scenario = arg;
        } else {
            std::fprintf(stderr, "fcswarm-plant: unexpected argument %s\n%s", arg.c_str(), kUsage);
            return kExitUsage;
        }
    }
    if (a.scenario.empty() || a.bus.empty()) {
        std::fprintf(stderr, "fcswarm-plant: %s\n%s", a.scenario.empty() ? "no scenario given" : "no --bus given",
                     kUsage);
        return kExitUsage;
    }
    return 0;
}

std::string id_list(const std::vector<int>& ids)
{
    std::ostringstream o;
    for (std::size_t i = 0; i < ids.size(); ++i) o << (i ? ", " : "") << ids[i];
    return o.str();
}

std::string seconds(double s)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", s);
    return b;
}

// What the control-group handlers collect.
struct Inbox {
    std::map<int, std::size_t> index;  // id -> UAV index
    std::vector<bool> hello, ready;
    bool started = false;       // the lockstep runs: a hello now is a UAV (re)joining
    std::vector<bool> rejoin;   // a hello since the lockstep started
    std::vector<int> ready_status;
    std::int64_t step = -1;  // the step whose commands are awaited
    bool realtime = false;   // commands of earlier steps are kept too (the newest)
    std::vector<fcswarm_command_t> cmd;
    std::vector<bool> got;
    std::vector<fcswarm_command_t> latest;  // realtime: the newest command of each UAV
    std::vector<bool> have_any;
    std::vector<fcswarm_telemetry_t> tel;  // with --log: telemetry(step) of each UAV
    long tel_late = 0;  // realtime: telemetry that came after its step had ended
    std::vector<bool> got_tel;
    std::vector<std::int64_t> newest;  // the newest step of a telemetry from each UAV
    long ignored = 0;   // commands of earlier steps (a UAV that fell behind, hold mode)
    fc_rx_counts rx{};  // every datagram handed to a handler (fc_rx.h)

    long find(int id) const
    {
        auto it = index.find(id);
        return it == index.end() ? -1 : static_cast<long>(it->second);
    }
};

// The handlers get messages that passed fc_rx_decode (rx_* below); an id that is not in
// the run, or a command of a step the plant has not reached (a node computes step k only
// after sensors(k)), is rejected and counted.
void on_hello(Inbox& in, const fcswarm_hello_t* m)
{
    const long i = in.find(m->id);
    if (i < 0) return fc_rx_reject(&in.rx, FC_RX_ID);
    in.hello[static_cast<std::size_t>(i)] = true;
    if (in.started) in.rejoin[static_cast<std::size_t>(i)] = true;
}

void on_ready(Inbox& in, const fcswarm_ready_t* m)
{
    const long i = in.find(m->id);
    if (i < 0) return fc_rx_reject(&in.rx, FC_RX_ID);
    in.ready[static_cast<std::size_t>(i)] = true;
    in.ready_status[static_cast<std::size_t>(i)] = m->status;
}

// The command of a UAV's step, from its telemetry (fc_command_from_telemetry_msg).
void take_command(Inbox& in, std::size_t x, const fcswarm_command_t& c)
{
    if (c.step != in.step && !in.realtime) {
        ++in.ignored;
        return;
    }
    if (in.realtime) {  // the newest command of a step <= the current one
        if (!in.have_any[x] || c.step > in.latest[x].step) in.latest[x] = c;
        in.have_any[x] = true;
        if (c.step != in.step) return;
    }
    in.cmd[x] = c;
    in.got[x] = true;
}

// A node's one datagram per step: its telemetry, which carries the command (the plant
// acts on the command, so its fields must be finite, unlike the rest of a telemetry of a
// diverging run, which is recorded as it is).
void on_telemetry(Inbox& in, const fcswarm_telemetry_t* m)
{
    const long i = in.find(m->id);
    if (i < 0) return fc_rx_reject(&in.rx, FC_RX_ID);
    if (!std::isfinite(m->thrust) || !std::isfinite(m->alpha) || !std::isfinite(m->phi))
        return fc_rx_reject(&in.rx, FC_RX_NONFINITE);
    if (m->step > in.step) return fc_rx_reject(&in.rx, FC_RX_STEP);
    if (m->step < in.step) ++in.tel_late;
    const std::size_t x = static_cast<std::size_t>(i);
    in.newest[x] = std::max<std::int64_t>(in.newest[x], m->step);
    fcswarm_command_t c;
    fc_command_from_telemetry_msg(m, &c);
    take_command(in, x, c);
    if (m->step != in.step) return;
    in.tel[x] = *m;
    in.got_tel[x] = true;
}

// LCM hands the raw datagram here: only what fc_rx_decode accepts reaches a handler.
template <typename Msg, fc_msg_type Type, void (*Handle)(Inbox&, const Msg*)>
void rx(const lcm_recv_buf_t* rbuf, const char*, void* u)
{
    Inbox& in = *static_cast<Inbox*>(u);
    Msg m;
    if (fc_rx_decode(Type, rbuf->data, rbuf->data_size, &m, &in.rx) == FC_RX_OK) Handle(in, &m);
}

extern "C" void rx_hello(const lcm_recv_buf_t* b, const char* c, void* u)
{
    rx<fcswarm_hello_t, FC_MSG_HELLO, on_hello>(b, c, u);
}
extern "C" void rx_ready(const lcm_recv_buf_t* b, const char* c, void* u)
{
    rx<fcswarm_ready_t, FC_MSG_READY, on_ready>(b, c, u);
}
extern "C" void rx_telemetry(const lcm_recv_buf_t* b, const char* c, void* u)
{
    rx<fcswarm_telemetry_t, FC_MSG_TELEMETRY, on_telemetry>(b, c, u);
}

std::string rx_summary(const fc_rx_counts& c)
{
    char line[512];
    fc_rx_format(&c, line, sizeof line);
    return line;
}

class PlantProcess {
public:
    PlantProcess(const Args& a, Scenario& sc, const fc_bus& bus) : args_(a), sc_(sc), bus_(bus), ss_(sc)
    {
        control_rx_.fd = -1;  // not open yet
        tx_->fd = -1;
    }
    ~PlantProcess()
    {
        for (lcm_t* l : owned_) lcm_destroy(l);
        fc_udpm_close(&control_rx_);
        fc_udpm_tx_close(tx_.get());
    }

    int run();
    static int print_layout(const Scenario& sc, const SwarmStep& ss, const fc_bus& bus);

private:
    lcm_t* open(fc_bus_class cls, int id);
    int pump(double deadline);  // 1 handled, 0 deadline, -1 signal/error
    void publish(lcm_t* l, const char* ch, const std::vector<std::uint8_t>& b)
    {
        fc_runkey_publish(l, ch, b.data(), b.size());
    }
    void send_config(std::size_t i, std::int64_t start_step = 0);
    // A UAV process (re)joins at step k: hello (unless already heard), its configuration
    // with start_step k, ready. 0 when it is ready, else the reason it is not.
    std::string rejoin(std::size_t i, std::int64_t k, double timeout, int& rc);
    // `event WHAT uav=ID step=K t=T` on stdout: the launcher acts on crash and restart.
    void event(const char* what, std::size_t i, std::int64_t k) const
    {
        std::printf("event %s uav=%d step=%lld t=%.17g\n", what, ss_.id(i), static_cast<long long>(k),
                    static_cast<double>(k) * sc_.dt_s);
        std::fflush(stdout);
    }
    void ensure_start();
    void authenticate_log();
    int finish(const std::string& status, const std::string& word, int code, const std::string& err);
    std::vector<int> missing(const std::vector<bool>& have, const std::vector<bool>* skip = nullptr) const;

    const Args& args_;
    Scenario& sc_;
    fc_bus bus_;
    SwarmStep ss_;
    std::unique_ptr<Plant> plant_;
    std::vector<lcm_t*> owned_;
    lcm_t* control_ = nullptr;  // publishes run_info, truth, shutdown
    fc_udpm control_rx_{};      // receives hello, ready, telemetry (fc_udpm.h)
    std::unique_ptr<fc_udpm_buffers> rx_buffers_ = std::make_unique<fc_udpm_buffers>();
    std::vector<lcm_t*> inbound_;
    // the step's sensors and targets in one sendmmsg (fc_udpm.h), to each UAV's inbound group
    std::unique_ptr<fc_udpm_tx> tx_ = std::make_unique<fc_udpm_tx>();
    std::vector<fc_udpm_dest> to_inbound_;
    Inbox in_;
    // Step k's records and truth, written to the log and published once sensors(k + 1) are
    // out (flush_step): the nodes compute step k + 1 meanwhile. The log's bytes and order
    // are the same (telemetry and command of each UAV, truth, tag).
    struct StepRecords {
        bool pending = false;
        std::int64_t k = 0;
        std::vector<fcswarm_telemetry_t> tel;
        std::vector<fcswarm_command_t> cmd;
        std::vector<bool> log_tel, log_cmd;
        std::vector<std::int64_t> utime;
        TruthMsg truth;
    } rec_;
    void flush_step(bool publish_commands = true);
    std::unique_ptr<EventLogWriter> log_;  // --log
    sigset_t wait_mask_{};
    bool started_ = false;
    std::int64_t steps_ = 0;
    Progress progress_{500, 0.01};
};

lcm_t* PlantProcess::open(fc_bus_class cls, int id)
{
    if (bus_.single && control_ != nullptr) return control_;
    char url[256], err[256];
    if (fc_bus_url(&bus_, cls, id, url, sizeof url, err, sizeof err) != 0) throw std::runtime_error(err);
    lcm_t* l = lcm_create(url);
    if (l == nullptr) throw std::runtime_error(std::string("cannot open the bus ") + url);
    owned_.push_back(l);
    return l;
}

int PlantProcess::pump(double deadline)
{
    const int fd = control_rx_.fd;
    double left = std::max(0.0, deadline - now_s());
    fd_set set;
    FD_ZERO(&set);
    FD_SET(fd, &set);
    timespec ts;
    ts.tv_sec = static_cast<time_t>(left);
    ts.tv_nsec = static_cast<long>((left - static_cast<double>(ts.tv_sec)) * 1e9);
    const int rc = pselect(fd + 1, &set, nullptr, nullptr, &ts, &wait_mask_);
    if (g_signal) return -1;
    if (rc < 0) return errno == EINTR ? 0 : -1;
    if (rc == 0) return 0;
    if (fc_udpm_drain(&control_rx_, rx_buffers_.get()) < 0) {
        std::fprintf(stderr, "fcswarm-plant: receiving on port %d: %s\n", control_rx_.port, std::strerror(errno));
        return -1;
    }
    return 1;
}

std::vector<int> PlantProcess::missing(const std::vector<bool>& have, const std::vector<bool>* skip) const
{
    std::vector<int> ids;
    for (std::size_t i = 0; i < have.size(); ++i)
        if (!have[i] && !(skip && (*skip)[i])) ids.push_back(ss_.id(i));
    return ids;
}

void PlantProcess::send_config(std::size_t i, std::int64_t start_step)
{
    fc_config_msg cm;
    ss_.config(i, cm, start_step);
    char ch[64];
    fc_bus_channel(ch, sizeof ch, FC_CH_CONFIG, ss_.id(i));
    cm.msg.realtime = args_.realtime ? 1 : 0;
    FC_RUNKEY_PUBLISH(fcswarm_node_config_t, inbound_[i], ch, &cm.msg);
}

std::string PlantProcess::rejoin(std::size_t i, std::int64_t k, double timeout, int& rc)
{
    rc = 0;
    const double deadline = now_s() + timeout;
    while (!in_.hello[i]) {
        if (now_s() >= deadline)
            return "timeout after " + seconds(timeout) + " s waiting for hello from UAV " + std::to_string(ss_.id(i)) +
                   " to restart at step " + std::to_string(k);
        if ((rc = pump(deadline)) < 0) return "";
    }
    in_.ready[i] = false;
    double resend = 0.0;
    while (!in_.ready[i]) {
        const double t = now_s();
        if (t >= deadline)
            return "timeout after " + seconds(timeout) + " s waiting for ready from UAV " + std::to_string(ss_.id(i)) +
                   " restarting at step " + std::to_string(k);
        if (t >= resend) {  // a config or a ready was lost: send again
            send_config(i, k);
            resend = t + 0.5;
        }
        if ((rc = pump(std::min(deadline, resend))) < 0) return "";
    }
    in_.rejoin[i] = false;
    if (in_.ready_status[i] != FC_OK) {
        const fc_status st = static_cast<fc_status>(in_.ready_status[i]);
        return "UAV " + std::to_string(ss_.id(i)) + " refused its configuration at its restart: " +
               fc_status_name(st) + " (" + fc_status_field(st) + ")";
    }
    return "";
}

// With the scenario's key file the log is authenticated (run_io.hpp LogChain) as the
// batch's is: the same tag records, the same bytes.
void PlantProcess::authenticate_log()
{
    if (sc_.key_file.empty()) return;
    std::uint8_t master[FC_AUTH_KEY_BYTES];
    char err[512];
    if (fc_keyfile_load(sc_.key_file.c_str(), master, err, sizeof err) != 0)
        throw std::runtime_error(std::string("the log's key: ") + err);
    RunInfoMsg ri;
    ss_.run_info(FCSWARM_RUN_INFO_T_PHASE_START, "running", 0, ri);
    try {
        log_->authenticate(std::make_unique<LogChain>(master, ri.toml));
    } catch (...) {
        fc_keyfile_wipe(master, sizeof master);
        throw;
    }
    fc_keyfile_wipe(master, sizeof master);
}

void PlantProcess::ensure_start()
{
    if (started_) return;
    started_ = true;
    RunInfoMsg ri;
    ss_.run_info(FCSWARM_RUN_INFO_T_PHASE_START, "running", 0, ri);
    FC_RUNKEY_PUBLISH(fcswarm_run_info_t, control_, FC_CH_RUN_INFO, ri.msg());
    if (log_) {  // the records the batch writes before step 0
        log_->write(FC_CH_RUN_INFO, FCS_ENCODE(fcswarm_run_info_t, ri.msg()), 0);
        for (std::size_t i = 0; i < ss_.size(); ++i) {
            fcswarm_hello_t h{};
            h.id = ss_.id(i);
            log_->write(FC_CH_HELLO, FCS_ENCODE(fcswarm_hello_t, &h), 0);
        }
        for (std::size_t i = 0; i < ss_.size(); ++i) {
            fcswarm_ready_t r{};
            r.id = ss_.id(i);
            r.status = FC_OK;
            log_->write(FC_CH_READY, FCS_ENCODE(fcswarm_ready_t, &r), 0);
        }
    }
}

void PlantProcess::flush_step(bool publish_commands)
{
    if (!rec_.pending) return;
    rec_.pending = false;
    const std::size_t n = rec_.tel.size();
    const fcswarm_truth_t* truth = rec_.truth.msg();
    FC_RUNKEY_PUBLISH(fcswarm_truth_t, control_, FC_CH_TRUTH, truth);
    if (!log_ && publish_commands) {  // a logger on the control group writes the log: the
        // commands the plant took from the telemetry go on FCS_CMD, so that it has the batch's records
        for (std::size_t i = 0; i < n; ++i)
            if (rec_.log_cmd[i]) FC_RUNKEY_PUBLISH(fcswarm_command_t, control_, FC_CH_CMD, &rec_.cmd[i]);
    }
    if (!log_) return;
    for (std::size_t i = 0; i < n; ++i) {  // in the batch's order: telemetry and command of each UAV, then truth
        if (rec_.log_tel[i]) FCS_LOG(*log_, FC_CH_TEL, fcswarm_telemetry_t, &rec_.tel[i], rec_.utime[i]);
        if (rec_.log_cmd[i]) FCS_LOG(*log_, FC_CH_CMD, fcswarm_command_t, &rec_.cmd[i], rec_.utime[i]);
    }
    FCS_LOG(*log_, FC_CH_TRUTH, fcswarm_truth_t, truth, rec_.truth.head.utime);
    log_->tag(static_cast<std::int32_t>(rec_.k), rec_.truth.head.utime);  // closes the step's records
}

// END record, shutdown to the log and every node, the done line, the error line.
int PlantProcess::finish(const std::string& status_in, const std::string& word, int code, const std::string& err)
{
    // the END record says how many datagrams were refused (fc_rx.h), when any were
    const std::uint64_t refused = fc_rx_total_rejected(&in_.rx);
    const std::string status =
        refused == 0 ? status_in : status_in + "; rejected " + std::to_string(refused) + " messages";
    flush_step();  // the last step's records before the END record
    if (refused > 0) std::fprintf(stderr, "fcswarm-plant: %s\n", rx_summary(in_.rx).c_str());
    if (tx_->failed > 0)  // sensors/targets the kernel refused to send (recovered as lost ones)
        std::fprintf(stderr, "fcswarm-plant: %llu datagrams refused when sent (last: %s)\n",
                     static_cast<unsigned long long>(tx_->failed), std::strerror(tx_->last_errno));
    ensure_start();
    const std::int64_t t_end = sim_utime(steps_, sc_.dt_s);
    RunInfoMsg ri;
    ss_.run_info(FCSWARM_RUN_INFO_T_PHASE_END, status, t_end, ri);
    FC_RUNKEY_PUBLISH(fcswarm_run_info_t, control_, FC_CH_RUN_INFO, ri.msg());
    const fcswarm_shutdown_t sd = SwarmStep::shutdown(t_end, steps_, status);
    if (log_) {
        log_->write(FC_CH_RUN_INFO, FCS_ENCODE(fcswarm_run_info_t, ri.msg()), t_end);
        log_->write(FC_CH_SHUTDOWN, FCS_ENCODE(fcswarm_shutdown_t, &sd), t_end);
        log_->close();
    }
    FC_RUNKEY_PUBLISH(fcswarm_shutdown_t, control_, FC_CH_SHUTDOWN, &sd);
    // a lost shutdown would leave a node waiting for its timeout: sent to the nodes'
    // groups kShutdownRepeats times, 10 ms apart (all lost: P^5, 3e-7 at 5 % loss)
    for (int r = 0; r < kShutdownRepeats && !bus_.single; ++r) {
        if (r > 0) pump(now_s() + 0.01);
        for (lcm_t* l : inbound_) FC_RUNKEY_PUBLISH(fcswarm_shutdown_t, l, FC_CH_SHUTDOWN, &sd);
    }
    if (!err.empty()) std::fprintf(stderr, "%s\n", err.c_str());
    progress_.done(word, steps_);
    return code;
}

int PlantProcess::print_layout(const Scenario& sc, const SwarmStep& ss, const fc_bus& bus)
{
    char url[256], err[256];
    auto u = [&](fc_bus_class c, int id) -> std::string {
        if (fc_bus_url(&bus, c, id, url, sizeof url, err, sizeof err) != 0) throw std::runtime_error(err);
        return url;
    };
    std::printf("{\"single\": %s, \"groups\": [\n", bus.single ? "true" : "false");
    std::printf("  {\"class\": \"control\", \"id\": 0, \"url\": \"%s\", \"port\": %d, \"joined_by\": [\"plant\", \"logger\"]}",
                u(FC_BUS_CONTROL, 0).c_str(), fc_bus_port(&bus, FC_BUS_CONTROL, 0));
    for (std::size_t i = 0; i < sc.size(); ++i)
        std::printf(",\n  {\"class\": \"inbound\", \"id\": %d, \"url\": \"%s\", \"port\": %d, \"joined_by\": [\"node%d\"]}",
                    ss.id(i), u(FC_BUS_INBOUND, ss.id(i)).c_str(), fc_bus_port(&bus, FC_BUS_INBOUND, ss.id(i)),
                    ss.id(i));
    for (std::size_t i = 0; i < sc.size(); ++i) {
        std::printf(",\n  {\"class\": \"neighbour\", \"id\": %d, \"url\": \"%s\", \"port\": %d, \"joined_by\": [",
                    ss.id(i), u(FC_BUS_NEIGHBOUR, ss.id(i)).c_str(), fc_bus_port(&bus, FC_BUS_NEIGHBOUR, ss.id(i)));
        const auto& r = ss.receivers(i);
        for (std::size_t j = 0; j < r.size(); ++j) std::printf("%s\"node%d\"", j ? ", " : "", ss.id(r[j]));
        std::printf("]}");
    }
    std::printf("\n]}\n");
    return kExitOk;
}

int PlantProcess::run()
{
    const std::size_t n = ss_.size();
    const double dt = sc_.dt_s;
    const std::int64_t n_steps =
        args_.duration > 0 ? static_cast<std::int64_t>(std::llround(args_.duration / dt)) : sc_.n_steps;
    const double timeout = sc_.bus.timeout_s;
    const bool hold = sc_.bus.on_timeout == OnTimeout::Hold;
    const double startup = args_.startup_timeout > 0 ? args_.startup_timeout : std::max(10.0, timeout);
    progress_ = Progress(static_cast<int>(args_.progress_every), dt);

    // every UAV id must fit the layout before anything is opened
    for (std::size_t i = 0; i < n; ++i)
        if (fc_bus_port(&bus_, FC_BUS_NEIGHBOUR, ss_.id(i)) < 0) {
            std::fprintf(stderr, "%s: uav %d: id cannot be on the bus (ids must be 1 .. %d)\n", sc_.path.c_str(),
                         ss_.id(i), FC_BUS_MAX_ID);
            return kExitUsage;
        }
    plant_ = std::make_unique<Plant>(sc_.plant);

    // SIGINT/SIGTERM stay blocked (LCM's threads inherit that) and are let in by pselect only
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigset_t block;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigprocmask(SIG_BLOCK, &block, &wait_mask_);
    sigdelset(&wait_mask_, SIGINT);
    sigdelset(&wait_mask_, SIGTERM);

    control_ = open(FC_BUS_CONTROL, 0);
    {
        char err[256];
        if (fc_udpm_open(&control_rx_, bus_.addr, fc_bus_port(&bus_, FC_BUS_CONTROL, 0), fc_bus_recv_buf(&bus_), err,
                         sizeof err) != 0)
            throw std::runtime_error(std::string("cannot join the control group: ") + err);
        control_rx_.counts = &in_.rx;  // datagrams without the run key's tag (fc_runkey.h)
    }
    for (std::size_t i = 0; i < n; ++i) inbound_.push_back(open(FC_BUS_INBOUND, ss_.id(i)));
    {
        char err[256];
        if (fc_udpm_tx_open(tx_.get(), fc_udpm_ttl(bus_.options), err, sizeof err) != 0)
            throw std::runtime_error(std::string("cannot open the bus: ") + err);
        to_inbound_.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            if (fc_udpm_dest_of(&to_inbound_[i], &bus_, FC_BUS_INBOUND, ss_.id(i)) != 0)
                throw std::runtime_error("uav " + std::to_string(ss_.id(i)) + ": id cannot be on the bus");
    }
    for (std::size_t i = 0; i < n; ++i) in_.index[ss_.id(i)] = i;
    in_.hello.assign(n, false);
    in_.rejoin.assign(n, false);
    in_.ready.assign(n, false);
    in_.ready_status.assign(n, 0);
    in_.cmd.assign(n, fcswarm_command_t{});
    in_.got.assign(n, false);
    in_.realtime = args_.realtime;
    in_.latest.assign(n, fcswarm_command_t{});
    in_.have_any.assign(n, false);
    in_.tel.assign(n, fcswarm_telemetry_t{});
    in_.got_tel.assign(n, false);
    in_.newest.assign(n, -1);
    // the telemetry carries the command: one datagram per UAV and step
    std::vector<std::pair<const char*, lcm_msg_handler_t>> subs = {
        {FC_CH_HELLO, rx_hello}, {FC_CH_READY, rx_ready}, {FC_CH_TEL, rx_telemetry}};
    if (!args_.log.empty()) {
        log_ = std::make_unique<EventLogWriter>(args_.log);
        authenticate_log();
    }
    for (auto [ch, h] : subs)
        if (fc_udpm_subscribe(&control_rx_, ch, h, &in_) != 0)
            throw std::runtime_error(std::string("cannot subscribe to ") + ch);
    progress_.start();

    auto interrupted = [&]() {
        const std::string s = "interrupted: signal " + std::to_string(static_cast<int>(g_signal));
        return finish(s, "interrupted", kExitInterrupted, "fcswarm-plant: " + s);
    };
    auto bus_error = [&]() {
        return finish("error: bus failure (receiving on the control group)", "error", kExitError,
                      "fcswarm-plant: bus failure (receiving on the control group)");
    };

    // --- start-up: hello from everyone, configs, ready from everyone
    double deadline = now_s() + startup;
    while (!missing(in_.hello).empty()) {
        if (now_s() >= deadline) {
            const std::string m = "timeout after " + seconds(startup) + " s waiting for hello from UAV " +
                                  id_list(missing(in_.hello));
            return finish("timeout: " + m, "timeout", kExitTimeout, m);
        }
        const int rc = pump(deadline);
        if (rc < 0) return g_signal ? interrupted() : bus_error();
    }
    for (std::size_t i = 0; i < n; ++i) send_config(i);
    deadline = now_s() + startup;
    double resend = now_s() + 0.5;
    while (!missing(in_.ready).empty()) {
        const double t = now_s();
        if (t >= deadline) {
            const std::string m = "timeout after " + seconds(startup) + " s waiting for ready from UAV " +
                                  id_list(missing(in_.ready));
            return finish("timeout: " + m, "timeout", kExitTimeout, m);
        }
        if (t >= resend) {  // a config or a ready was lost: send again
            for (std::size_t i = 0; i < n; ++i)
                if (!in_.ready[i]) send_config(i);
            resend = t + 0.5;
        }
        const int rc = pump(std::min(deadline, resend));
        if (rc < 0) return g_signal ? interrupted() : bus_error();
    }
    for (std::size_t i = 0; i < n; ++i)
        if (in_.ready_status[i] != FC_OK) {
            const fc_status st = static_cast<fc_status>(in_.ready_status[i]);
            const std::string m = "UAV " + std::to_string(ss_.id(i)) + " refused its configuration: " +
                                  fc_status_name(st) + " (" + fc_status_field(st) + ")";
            return finish("error: " + m, "error", kExitError, m);
        }
    ensure_start();
    in_.started = true;

    // --- the lockstep
    std::vector<Eigen::Vector3d> commands(n, Eigen::Vector3d::Zero());
    std::vector<bool> have_last(n, false), lost(n, false), held(n, false);
    std::vector<long> held_count(n, 0);
    std::vector<std::int64_t> first_held(n, -1), lost_since(n, -1), silent_at(n, 0);
    std::vector<bool> down(n, false);
    std::ostringstream events;  // unscheduled rejoins, for the END status
    std::vector<long> late(n, 0), absent(n, 0);  // realtime: commands of an earlier step / none
    fcswarm_target_t target{};
    char ch[64];
    const bool any_target = ss_.any_hears_target();
    progress_.start();

    const double t_run0 = now_s();
    const double rate = args_.max_rtf > 0 ? args_.max_rtf : 1.0;  // realtime: wall-clock rate
    for (std::int64_t k = 0; k < n_steps; ++k) {
        if (args_.max_rtf > 0 && !args_.realtime) {  // pacing: step k starts no earlier than k dt / R after step 0
            const double due = t_run0 + static_cast<double>(k) * dt / args_.max_rtf;
            while (now_s() < due)
                if (pump(due) < 0) return g_signal ? interrupted() : bus_error();
        }
        in_.step = k;
        // a hello during the lockstep is a new process only from a UAV whose command of
        // step k - 1 did not come: the same run's hello replayed (it passes the run key)
        // for a UAV that computes is ignored (sitl/common/PROTOCOL.md, "The run key")
        const std::vector<bool> answered = in_.got;
        std::fill(in_.got.begin(), in_.got.end(), false);
        std::fill(in_.got_tel.begin(), in_.got_tel.end(), !log_);
        // [[network.crash]]: the launcher kills the process at the crash and starts a
        // new one at the restart, which joins through hello -> config -> ready
        for (std::size_t i = 0; i < n; ++i) {
            const bool was_down = down[i];
            down[i] = ss_.down(i, k);
            if (down[i] && !was_down) {
                event("crash", i, k);
                in_.hello[i] = false;
                in_.rejoin[i] = false;
            } else if (!down[i] && was_down) {
                event("restart", i, k);
                int rc = 0;
                const std::string m = rejoin(i, k, startup, rc);
                if (rc < 0) return g_signal ? interrupted() : bus_error();
                if (!m.empty()) return finish("timeout: " + m, "timeout", kExitTimeout, m);
                lost[i] = false;
            } else if (!down[i] && in_.rejoin[i] && !answered[i]) {  // a process started again after it died
                int rc = 0;
                const std::string m = rejoin(i, k, startup, rc);
                if (rc < 0) return g_signal ? interrupted() : bus_error();
                if (!m.empty()) return finish("timeout: " + m, "timeout", kExitTimeout, m);
                event("rejoin", i, k);
                std::fprintf(stderr, "UAV %d: a new process joined at step %lld\n", ss_.id(i),
                             static_cast<long long>(k));
                events << "; UAV " << ss_.id(i) << " rejoined at step " << k;
            }
        }
        if (any_target) ss_.target(*plant_, target);
        std::vector<fcswarm_sensors_t> sensors(n);
        // target(k) (if it hears it) and sensors(k), queued (fc_udpm_tx; a message too long
        // for one datagram, none here, through LCM)
        auto send_inputs = [&](std::size_t i) {
            if (ss_.hears_target(i)) {
                fc_bus_channel(ch, sizeof ch, FC_CH_TARGET, ss_.id(i));
                if (FC_UDPM_QUEUE(fcswarm_target_t, tx_.get(), &to_inbound_[i], ch, &target) != 0)
                    FC_RUNKEY_PUBLISH(fcswarm_target_t, inbound_[i], ch, &target);
            }
            fc_bus_channel(ch, sizeof ch, FC_CH_SENSORS, ss_.id(i));
            if (FC_UDPM_QUEUE(fcswarm_sensors_t, tx_.get(), &to_inbound_[i], ch, &sensors[i]) != 0)
                FC_RUNKEY_PUBLISH(fcswarm_sensors_t, inbound_[i], ch, &sensors[i]);
        };
        // a refused datagram is a lost one (a full send buffer): the resend below recovers it
        auto send_queued = [&]() { (void)fc_udpm_tx_flush(tx_.get()); };
        // a logger records in the order it receives: truth(k - 1) and its commands before
        // any telemetry(k), as the batch writes them
        if (!log_) flush_step();
        for (std::size_t i = 0; i < n; ++i) {
            if (down[i]) continue;
            ss_.sensors(*plant_, i, sensors[i]);
            send_inputs(i);
        }
        send_queued();  // every UAV's inputs in one system call
        flush_step();   // step k - 1's truth and records while the nodes compute step k
        if (args_.realtime) {
            // no lockstep: step k ends at (k + 1) dt / rate of wall clock, whatever came
            const double end = t_run0 + static_cast<double>(k + 1) * dt / rate;
            while (now_s() < end)  // the plant keeps the wall-clock rate
                if (pump(end) < 0) return g_signal ? interrupted() : bus_error();
            for (std::size_t i = 0; i < n; ++i) {
                held[i] = !in_.got[i];
                if (down[i]) continue;
                if (in_.got[i]) {
                    commands[i] = SwarmStep::command(in_.cmd[i]);
                } else if (in_.have_any[i]) {
                    ++late[i];
                    commands[i] = SwarmStep::command(in_.latest[i]);
                } else {
                    ++absent[i];  // nothing yet: the plant's initial command (zero)
                }
            }
        } else {
        // wait for every command(k) (hold: not for the UAVs already found silent)
        deadline = now_s() + timeout;
        std::vector<bool> skip(n);
        double resend = now_s() + FC_RESEND_S;
        for (;;) {
            // hold: a UAV found silent is not waited for, unless it computes again: once a
            // telemetry of the step it was found silent at or later has come (late: the
            // plant went on without it) it is waited for, else a UAV that resumes (a
            // stopped process, one that rejoins at the plant's step) would stay behind
            // the plant, which does not wait for it, for ever
            for (std::size_t i = 0; i < n; ++i) skip[i] = (lost[i] && in_.newest[i] < silent_at[i]) || down[i];
            std::vector<bool> have(n);
            for (std::size_t i = 0; i < n; ++i) have[i] = in_.got[i] && in_.got_tel[i];
            const std::vector<int> miss = missing(have, &skip);
            if (miss.empty()) break;
            if (now_s() >= deadline) {
                const std::string m = "timeout after " + seconds(timeout) + " s waiting for command of step " +
                                      std::to_string(k) + " from UAV " + id_list(miss);
                bool can_hold = hold;
                for (int id : miss) can_hold = can_hold && have_last[in_.index[id]];
                if (!can_hold) return finish("timeout: " + m, "timeout", kExitTimeout, m);
                std::fprintf(stderr, "%s; holding their last command (on_timeout = hold)\n", m.c_str());
                for (int id : miss) {
                    lost[in_.index[id]] = true;
                    silent_at[in_.index[id]] = k;
                    if (lost_since[in_.index[id]] < 0) lost_since[in_.index[id]] = k;
                }
                break;
            }
            // lost by the kernel? the node answers a repeat with its outputs. Only when the
            // plant writes the log: a logger would record a re-sent telemetry or command
            // twice, and without kernel loss a late command is slow, not lost
            if (log_ && now_s() >= resend) {
                for (int id : miss) send_inputs(in_.index[id]);
                send_queued();
                resend = now_s() + FC_RESEND_S;
            }
            const int rc = pump(std::min(deadline, resend));
            if (rc < 0) return g_signal ? interrupted() : bus_error();
        }
        for (std::size_t i = 0; i < n; ++i) {
            held[i] = !in_.got[i];
            if (down[i]) continue;  // its failsafe: the last command held (docs/interpretations.md)
            if (in_.got[i]) {
                if (lost[i]) std::fprintf(stderr, "UAV %d is back at step %lld\n", ss_.id(i), static_cast<long long>(k));
                lost[i] = false;
                lost_since[i] = -1;
                commands[i] = SwarmStep::command(in_.cmd[i]);
                have_last[i] = true;
            } else {
                ++held_count[i];
                if (first_held[i] < 0) first_held[i] = k;
            }
        }
        }  // lockstep
        // step k's records (realtime: what came in time), written once sensors(k + 1) are out
        rec_.k = k;
        rec_.tel = in_.tel;
        rec_.cmd = in_.cmd;
        rec_.log_tel.assign(n, false);
        rec_.log_cmd.assign(n, false);
        rec_.utime.assign(n, 0);
        for (std::size_t i = 0; i < n; ++i) {
            rec_.log_tel[i] = log_ && in_.got_tel[i] && !down[i];
            rec_.log_cmd[i] = in_.got[i];
            rec_.utime[i] = sensors[i].utime;
        }
        try {
            ss_.truth(plant_->step(commands), held, rec_.truth);
        } catch (const PlantDiverged& e) {
            std::vector<UavTruth> last;
            for (std::size_t i = 0; i < n; ++i) last.push_back(plant_->truth(i));
            ss_.truth(last, held, rec_.truth);
            rec_.pending = true;
            flush_step(false);  // truth(k), the last valid state (no FCS_CMD: as before)
            steps_ = k + 1;
            return finish(std::string("diverged: ") + e.what(), "diverged", kExitDiverged, e.what());
        }
        rec_.pending = true;
        steps_ = k + 1;
        progress_.step_done(k);
        if (g_signal) return interrupted();
    }

    std::string status = "ok";
    long total_held = 0;
    std::ostringstream h;
    for (std::size_t i = 0; i < n; ++i)
        if (held_count[i] > 0) {
            h << (total_held ? ", " : "") << "UAV " << ss_.id(i) << ": " << held_count[i] << " from step "
              << first_held[i];
            total_held += held_count[i];
        }
    if (total_held > 0) status += "; held " + std::to_string(total_held) + " commands (" + h.str() + ")";
    if (args_.realtime) {
        long nl = 0, na = 0;
        for (std::size_t i = 0; i < n; ++i) {
            nl += late[i];
            na += absent[i];
        }
        status += "; realtime: " + std::to_string(nl) + " commands late (an earlier step's applied), " +
                  std::to_string(na) + " missing, " + std::to_string(in_.tel_late) + " telemetry late";
    }
    status += events.str();
    std::vector<int> gone;
    for (std::size_t i = 0; i < n; ++i)
        if (lost[i]) gone.push_back(ss_.id(i));
    if (!gone.empty()) status += "; never came back: UAV " + id_list(gone);
    return finish(status, "ok", kExitOk, "");
}

}  // namespace

int main(int argc, char** argv)
{
    Args args;
    if (const int rc = parse_args(argc, argv, args)) return rc;
    fc_bus bus;
    char err[256];
    if (fc_bus_parse(args.bus.c_str(), &bus, err, sizeof err) != 0) {
        std::fprintf(stderr, "fcswarm-plant: %s\n", err);
        return kExitUsage;
    }
    bus.single = args.single;
    Scenario sc;
    try {
        sc = load_scenario(args.scenario);
    } catch (const ScenarioError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitUsage;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", args.scenario.c_str(), e.what());
        return kExitUsage;
    }
    if (args.duration > 0) {  // the run_info record must say how long this run is
        sc.n_steps = static_cast<std::int64_t>(std::llround(args.duration / sc.dt_s));
        sc.duration_s = static_cast<double>(sc.n_steps) * sc.dt_s;
    }
    try {
        if (args.print_layout) {
            SwarmStep ss(sc);
            return PlantProcess::print_layout(sc, ss, bus);
        }
        fc_runkey_note_unauthenticated("fcswarm-plant");
        PlantProcess p(args, sc, bus);
        return p.run();
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "%s: %s\n", args.scenario.c_str(), e.what());
        return kExitUsage;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fcswarm-plant: %s\n", e.what());
        return kExitError;
    }
}
