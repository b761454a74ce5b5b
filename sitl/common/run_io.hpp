// Helpers shared by fcswarm-plant and fcswarm-batch: LCM encoding of the generated C
// types, an LCM event-log writer, the progress/done lines, the exit codes, and the
// parsing of command-line numbers.
#ifndef FCSWARM_RUN_IO_HPP
#define FCSWARM_RUN_IO_HPP

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/eventlog.h>

namespace fcswarm {

// Exit codes of fcswarm-plant, fcswarm-batch and fcswarm-node.
enum ExitCode {
    kExitOk = 0,
    kExitError = 1,     // anything else (I/O, bus, a node refusing its configuration)
    kExitUsage = 2,     // bad arguments or a refused scenario file
    kExitDiverged = 3,  // PlantDiverged
    kExitTimeout = 4,   // a lockstep wait ran out
    kExitInterrupted = 130
};

// A command-line number: the whole of s, finite.
inline bool parse_number(const char* s, double& out)
{
    char* end = nullptr;
    errno = 0;
    out = std::strtod(s, &end);
    return errno == 0 && end != s && *end == '\0' && std::isfinite(out);
}

// The LCM encoding of one message of a generated C type T.
template <class T>
std::vector<std::uint8_t> encode_with(const T* msg, int (*size)(const T*), int (*enc)(void*, int, int, const T*))
{
    const int n = size(msg);
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(n));
    if (enc(buf.data(), 0, n, msg) != n) throw std::runtime_error("LCM encoding failed");
    return buf;
}
// FCS_ENCODE(fcswarm_truth_t, &msg)
#define FCS_ENCODE(type, ptr) ::fcswarm::encode_with<type>((ptr), type##_encoded_size, type##_encode)

// An LCM event log being written (lcm_eventlog_create / lcm_eventlog_write_event).
class EventLogWriter {
public:
    explicit EventLogWriter(const std::string& path) : log_(lcm_eventlog_create(path.c_str(), "w"))
    {
        if (log_ == nullptr) throw std::runtime_error("cannot create log " + path);
    }
    ~EventLogWriter() { close(); }
    EventLogWriter(const EventLogWriter&) = delete;
    EventLogWriter& operator=(const EventLogWriter&) = delete;

    // timestamp: the message's simulated utime (a batch log has no wall clock).
    void write(const char* channel, const std::vector<std::uint8_t>& data, std::int64_t timestamp)
    {
        lcm_eventlog_event_t ev{};
        ev.eventnum = count_++;
        ev.timestamp = timestamp;
        ev.channellen = static_cast<std::int32_t>(std::char_traits<char>::length(channel));
        ev.datalen = static_cast<std::int32_t>(data.size());
        ev.channel = const_cast<char*>(channel);
        ev.data = const_cast<std::uint8_t*>(data.data());
        if (lcm_eventlog_write_event(log_, &ev) != 0) throw std::runtime_error("cannot write the log");
    }
    void close()
    {
        if (log_ != nullptr) {
            std::fflush(log_->f);
            lcm_eventlog_destroy(log_);
            log_ = nullptr;
        }
    }

private:
    lcm_eventlog_t* log_;
    std::int64_t count_ = 0;
};

// `progress step=1200 t=12.00 rtf=31.5` every `every` steps, and the final
// `done status=ok steps=20000 t=200.00 wall=0.45`, on stdout, flushed.
class Progress {
public:
    Progress(int every, double dt) : every_(every), dt_(dt) {}
    void start() { t0_ = std::chrono::steady_clock::now(); }
    double wall() const
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    // After step k (0-based) has been taken.
    void step_done(std::int64_t k)
    {
        const std::int64_t steps = k + 1;
        if (every_ > 0 && steps % every_ == 0) {
            const double t = static_cast<double>(steps) * dt_, w = wall();
            std::printf("progress step=%lld t=%.2f rtf=%.1f\n", static_cast<long long>(steps), t,
                        w > 0.0 ? t / w : 0.0);
            std::fflush(stdout);
        }
    }
    void done(const std::string& status_word, std::int64_t steps)
    {
        std::printf("done status=%s steps=%lld t=%.2f wall=%.3f\n", status_word.c_str(),
                    static_cast<long long>(steps), static_cast<double>(steps) * dt_, wall());
        std::fflush(stdout);
    }

private:
    int every_;
    double dt_;
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace fcswarm

#endif
