// Helpers shared by fcswarm-plant and fcswarm-batch: LCM encoding of the generated C
// types, an LCM event-log writer (with its own writer thread), the progress/done lines, the exit codes, and the
// parsing of command-line numbers.
#ifndef FCSWARM_RUN_IO_HPP
#define FCSWARM_RUN_IO_HPP

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fc_blake2s.h"
#include "fc_keyfile.h"
#include "log_lanes.hpp"
#include "fcswarm_command_t.h"
#include "fcswarm_log_tag_t.h"
#include "fcswarm_telemetry_t.h"
#include "fcswarm_truth_t.h"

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

// An LCM event log being written, in the format of lcm_eventlog_write_event (each event:
// magic 0xEDA1DA01, event number, timestamp, channel length, data length, all big-endian,
// then channel and data). The caller's thread only copies each message, as the C struct
// it is (telemetry, command, truth: `Deferred` below) or as encoded bytes, into a reused
// chunk of records; a thread of the writer's own encodes them (LCM's generated encoders),
// frames them and writes the file, so encoding and I/O run beside the simulation (on the
// second core where there is one). The bytes and their order are those of sequential
// writes (test_eventlog.cpp compares them with lcm_eventlog_write_event's).
class EventLogWriter;

// The channel of the log's tag records (log_tag_t); a log's own channel, never on a bus.
constexpr const char* kChLogTag = "FCS_LOG_TAG";

// The authentication chain of a log (lcmtypes/log_tag_t.lcm, PROTOCOL.md "Log
// authentication"): the log key K = BLAKE2s-256 keyed with the key file's master over
// "fcswarm log v2" || BLAKE2s-256(scenario_toml), and for each link c_k = BLAKE2s-128 keyed
// with K over c_{k-1} || the eight leaf digests (LogLanes, log_lanes.hpp) of the bytes of
// the file since the previous tag record. Holds K (wiped by the destructor) and never
// writes it; the master is not kept.
class LogChain {
public:
    static constexpr std::size_t kKeyBytes = 32, kTagBytes = 16;
    static constexpr const char* kDomain = "fcswarm log v2";

    LogChain(const std::uint8_t master[kKeyBytes], const std::string& scenario_toml)
        : lanes_(derive(master, scenario_toml, key_))
    {
        std::memset(prev_, 0, sizeof prev_);
    }
    ~LogChain() { fc_keyfile_wipe(key_, sizeof key_); }
    LogChain(const LogChain&) = delete;
    LogChain& operator=(const LogChain&) = delete;

    void absorb(const std::uint8_t* p, std::size_t n)
    {
        lanes_.absorb(p, n);
        absorbed_ += n;
    }
    std::uint64_t absorbed() const { return absorbed_; }  // since the previous tag
    // c_k of what was absorbed; the chain goes on from it.
    void close_link(std::uint8_t out[kTagBytes])
    {
        std::uint8_t in[kTagBytes + LogLanes::kDigestBytes];
        std::memcpy(in, prev_, kTagBytes);
        lanes_.finish(in + kTagBytes);
        if (fc_blake2s_hash(out, kTagBytes, key_, kKeyBytes, in, sizeof in) != 0)
            throw std::logic_error("blake2s link");
        fc_keyfile_wipe(in, sizeof in);
        std::memcpy(prev_, out, kTagBytes);
        absorbed_ = 0;
    }

private:
    // K into key, which it returns (for the leaves, which keep a copy).
    static const std::uint8_t* derive(const std::uint8_t master[kKeyBytes], const std::string& scenario_toml,
                         std::uint8_t key[kKeyBytes])
    {
        const std::size_t dl = std::char_traits<char>::length(kDomain);
        std::uint8_t in[64];
        std::memcpy(in, kDomain, dl);
        if (fc_blake2s_hash(in + dl, kKeyBytes, nullptr, 0,
                            reinterpret_cast<const std::uint8_t*>(scenario_toml.data()), scenario_toml.size()) != 0 ||
            fc_blake2s_hash(key, kKeyBytes, master, kKeyBytes, in, dl + kKeyBytes) != 0)
            throw std::runtime_error("log key derivation failed");
        fc_keyfile_wipe(in, sizeof in);
        return key;
    }
    std::uint8_t key_[kKeyBytes];  // declared before lanes_: derived first
    std::uint8_t prev_[kTagBytes];
    LogLanes lanes_;
    std::uint64_t absorbed_ = 0;
};

// How a message of type T waits for the writer thread: a plain copy of the struct for
// the types without pointers that a step logs per UAV, a deep copy for truth_t (its uav
// array), else (Deferred<T>::kind == 0) encoded at once by the caller.
template <class T>
struct Deferred {
    static constexpr int kind = 0;
};
template <>
struct Deferred<fcswarm_telemetry_t> {
    static constexpr int kind = 1;
};
template <>
struct Deferred<fcswarm_command_t> {
    static constexpr int kind = 1;
};
template <>
struct Deferred<fcswarm_truth_t> {
    static constexpr int kind = 2;
};

class EventLogWriter {
public:
    // threaded = false encodes and writes each full chunk in the caller's thread (for
    // comparison). An empty path: no log (every write returns at once, nothing is copied).
    explicit EventLogWriter(const std::string& path, bool threaded = true)
        : path_(path), f_(path.empty() ? nullptr : std::fopen(path.c_str(), "wb")), threaded_(threaded),
          enabled_(!path.empty())
    {
        if (enabled_ && f_ == nullptr) throw std::runtime_error("cannot create log " + path);
        if (enabled_ && threaded_) thread_ = std::thread([this] { drain(); });
    }
    ~EventLogWriter()
    {
        try {
            close();
        } catch (...) {
        }
    }
    EventLogWriter(const EventLogWriter&) = delete;
    EventLogWriter& operator=(const EventLogWriter&) = delete;

    // timestamp: the message's simulated utime (a batch log has no wall clock).
    void write(const char* channel, const std::vector<std::uint8_t>& data, std::int64_t timestamp)
    {
        if (!enabled_) return;
        std::memcpy(record(channel, timestamp, emit_bytes, data.size()), data.data(), data.size());
        commit();
    }
    // A message of a generated C type T, encoded into the log (by the writer thread for the
    // Deferred types): FCS_LOG(log, ch, type, ptr, ts).
    template <class T, int (*Size)(const T*), int (*Enc)(void*, int, int, const T*)>
    void write_msg(const char* channel, const T* msg, std::int64_t timestamp)
    {
        if (!enabled_) return;
        if constexpr (Deferred<T>::kind == 1) {
            std::memcpy(record(channel, timestamp, emit_plain<T, Size, Enc>, sizeof(T)), msg, sizeof(T));
        } else if constexpr (Deferred<T>::kind == 2) {  // truth_t: the struct, then its n records
            const std::size_t n = msg->n > 0 ? static_cast<std::size_t>(msg->n) : 0;
            std::uint8_t* d = record(channel, timestamp, emit_truth<Size, Enc>, sizeof(T) + n * sizeof(*msg->uav));
            std::memcpy(d, msg, sizeof(T));
            if (n > 0) std::memcpy(d + sizeof(T), msg->uav, n * sizeof(*msg->uav));
        } else {
            const int n = Size(msg);
            if (n < 0) throw std::runtime_error("LCM encoding failed");
            std::uint8_t* d = record(channel, timestamp, emit_bytes, static_cast<std::size_t>(n));
            if (Enc(d, 0, n, msg) != n) throw std::runtime_error("LCM encoding failed");
        }
        commit();
    }
    // Authenticates the log (LogChain): to be called before the first write; a tag record
    // then follows each tag() and closes the file (close()).
    void authenticate(std::unique_ptr<LogChain> chain)
    {
        if (!enabled_) return;
        if (cur_.size > 0 || count_ > 0) throw std::logic_error("EventLogWriter: authenticate after a write");
        chain_ = std::move(chain);
    }
    bool authenticated() const { return chain_ != nullptr; }
    // A tag record (log_tag_t) closing the records written since the previous one: after
    // the records of a step (its number), timestamp that of the step. Nothing without
    // authenticate(). Written by the emitting thread, in order with the records.
    void tag(std::int32_t step, std::int64_t timestamp)
    {
        if (!enabled_ || !chain_) return;
        std::memcpy(record(kChLogTag, timestamp, emit_tag, sizeof step), &step, sizeof step);
        untagged_ = false;
        commit();
    }
    // Writes what is buffered, waits for the writer thread, closes the file; throws if
    // any write (or a deferred encoding) failed. An authenticated log ends with a tag
    // record (step -1) over the records after the last tag().
    void close()
    {
        if (f_ == nullptr) return;
        if (chain_ && untagged_ && !failed_) tag(-1, last_ts_);
        handoff();
        if (threaded_) {
            {
                std::lock_guard<std::mutex> g(mu_);
                closing_ = true;
            }
            cv_.notify_all();
            thread_.join();
        }
        flush_out();
        const bool ok = std::fclose(f_) == 0 && !failed_;
        f_ = nullptr;
        chain_.reset();  // wipes the log key
        if (!ok) throw std::runtime_error("cannot write the log " + path_);
    }

private:
    static constexpr std::size_t kChunk = std::size_t{1} << 20;  // bytes handed to the thread at a time
    static constexpr std::size_t kMaxQueued = 8;                 // chunks in flight before the caller waits
    static constexpr std::size_t kAlign = 16;                    // of every record and its body

    // A byte buffer that grows without zero-filling (std::vector::resize would memset
    // every event's bytes before they are written).
    struct Chunk {
        std::unique_ptr<std::uint8_t[]> data;  // new[]: aligned for any fundamental type
        std::size_t size = 0, cap = 0;
        std::uint8_t* grow(std::size_t n)
        {
            if (size + n > cap) {
                const std::size_t c = std::max(size + n, cap + cap / 2 + kChunk);
                std::unique_ptr<std::uint8_t[]> d(new std::uint8_t[c]);
                if (size > 0) std::memcpy(d.get(), data.get(), size);
                data = std::move(d);
                cap = c;
            }
            std::uint8_t* p = data.get() + size;
            size += n;
            return p;
        }
    };
    // One message waiting for the writer thread: this header, the channel and its NUL,
    // padding to kAlign, the body (a struct or encoded bytes), padding to kAlign.
    using Emit = void (*)(EventLogWriter&, const char* channel, std::int64_t ts, const std::uint8_t* body,
                          std::size_t size);
    struct Record {
        Emit emit;
        std::int64_t timestamp;
        std::uint64_t channel_len, body_size, total;
    };
    static std::size_t padded(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

    std::uint8_t* record(const char* channel, std::int64_t timestamp, Emit emit, std::size_t body)
    {
        if (f_ == nullptr) throw std::logic_error("EventLogWriter: write after close of " + path_);
        if (failed_) throw std::runtime_error("cannot write the log " + path_);
        const std::size_t cl = std::char_traits<char>::length(channel);
        const std::size_t head = padded(sizeof(Record) + cl + 1), total = head + padded(body);
        std::uint8_t* p = cur_.grow(total);
        const Record r{emit, timestamp, cl, body, total};
        untagged_ = true;
        last_ts_ = timestamp;
        std::memcpy(p, &r, sizeof r);
        std::memcpy(p + sizeof r, channel, cl + 1);
        return p + head;
    }

    static void emit_bytes(EventLogWriter& w, const char* channel, std::int64_t ts, const std::uint8_t* body,
                           std::size_t size)
    {
        std::memcpy(w.frame(channel, size, ts), body, size);
    }
    template <class T, int (*Size)(const T*), int (*Enc)(void*, int, int, const T*)>
    static void emit_plain(EventLogWriter& w, const char* channel, std::int64_t ts, const std::uint8_t* body,
                           std::size_t)
    {
        T m;
        std::memcpy(&m, body, sizeof m);
        w.encode(channel, ts, &m, Size, Enc);
    }
    template <int (*Size)(const fcswarm_truth_t*), int (*Enc)(void*, int, int, const fcswarm_truth_t*)>
    static void emit_truth(EventLogWriter& w, const char* channel, std::int64_t ts, const std::uint8_t* body,
                           std::size_t size)
    {
        fcswarm_truth_t m;
        std::memcpy(&m, body, sizeof m);
        const std::size_t n = (size - sizeof m) / sizeof(*m.uav);
        std::vector<fcswarm_uav_truth_t>& uav = w.uav_scratch_;
        uav.resize(n);
        if (n > 0) std::memcpy(uav.data(), body + sizeof m, n * sizeof(*m.uav));
        m.uav = uav.data();
        w.encode(channel, ts, &m, Size, Enc);
    }
    // The tag record: framed like any event; the chain absorbs the output since the
    // previous tag record up to its tag field, whose value is then written in place.
    static void emit_tag(EventLogWriter& w, const char* channel, std::int64_t ts, const std::uint8_t* body,
                         std::size_t)
    {
        fcswarm_log_tag_t m{};
        std::memcpy(&m.step, body, sizeof m.step);
        m.seq = w.tags_++;
        m.events = static_cast<std::int32_t>(w.untagged_events_);
        const int n = fcswarm_log_tag_t_encoded_size(&m);
        std::uint8_t* d = w.frame(channel, static_cast<std::size_t>(n), ts);
        const std::size_t field = static_cast<std::size_t>(n) - LogChain::kTagBytes;  // tag is the last field
        std::uint8_t* start = w.out_.data.get() + w.hashed_;
        m.bytes = static_cast<std::int64_t>(w.chain_->absorbed() + static_cast<std::uint64_t>(d + field - start));
        if (fcswarm_log_tag_t_encode(d, 0, n, &m) != n) {
            w.failed_ = true;
            return;
        }
        w.chain_->absorb(start, static_cast<std::size_t>(d + field - start));
        w.chain_->close_link(d + field);
        w.hashed_ = w.out_.size;
        w.untagged_events_ = 0;
    }
    template <class T>
    void encode(const char* channel, std::int64_t ts, const T* m, int (*size)(const T*),
                int (*enc)(void*, int, int, const T*))
    {
        const int n = size(m);
        if (n < 0) {
            failed_ = true;
            return;
        }
        std::uint8_t* d = frame(channel, static_cast<std::size_t>(n), ts);
        if (enc(d, 0, n, m) != n) failed_ = true;
    }

    static void put_be(std::uint8_t* p, std::uint64_t v, int bytes)
    {
        for (int i = bytes - 1; i >= 0; --i, v >>= 8) p[i] = static_cast<std::uint8_t>(v & 0xffu);
    }
    // Appends an event's header and channel to the output; returns where its data of
    // length n goes. Called by the thread that emits (the writer's, or the caller's when
    // not threaded), which alone numbers the events.
    std::uint8_t* frame(const char* channel, std::size_t n, std::int64_t timestamp)
    {
        const std::size_t cl = std::char_traits<char>::length(channel);
        std::uint8_t* p = out_.grow(28 + cl + n);
        put_be(p, 0xEDA1DA01u, 4);
        put_be(p + 4, static_cast<std::uint64_t>(count_++), 8);
        ++untagged_events_;
        put_be(p + 12, static_cast<std::uint64_t>(timestamp), 8);
        put_be(p + 20, static_cast<std::uint64_t>(cl), 4);
        put_be(p + 24, static_cast<std::uint64_t>(n), 4);
        std::memcpy(p + 28, channel, cl);
        return p + 28 + cl;
    }
    // Encodes and frames every record of a chunk into the output, writing the output
    // whenever it is full.
    void emit_all(const Chunk& c)
    {
        for (std::size_t at = 0; at < c.size;) {
            Record r;
            std::memcpy(&r, c.data.get() + at, sizeof r);
            const char* channel = reinterpret_cast<const char*>(c.data.get() + at + sizeof r);
            r.emit(*this, channel, r.timestamp, c.data.get() + at + padded(sizeof r + r.channel_len + 1),
                   static_cast<std::size_t>(r.body_size));
            at += static_cast<std::size_t>(r.total);
            if (out_.size >= kChunk) flush_out();
        }
    }
    void flush_out()
    {
        if (out_.size == 0) return;
        if (chain_) chain_->absorb(out_.data.get() + hashed_, out_.size - hashed_);
        hashed_ = 0;
        if (!failed_ && std::fwrite(out_.data.get(), 1, out_.size, f_) != out_.size) failed_ = true;
        out_.size = 0;
    }
    void commit()
    {
        if (cur_.size >= kChunk) handoff();
    }
    void handoff()
    {
        if (cur_.size == 0) return;
        if (!threaded_) {
            emit_all(cur_);
            cur_.size = 0;
            return;
        }
        Chunk next;
        {
            std::unique_lock<std::mutex> g(mu_);
            cv_.wait(g, [this] { return queue_.size() < kMaxQueued; });
            queue_.push_back(std::move(cur_));
            if (!spare_.empty()) {
                next = std::move(spare_.back());
                spare_.pop_back();
            }
        }
        cv_.notify_all();
        next.size = 0;
        cur_ = std::move(next);
    }
    void drain()
    {
        for (;;) {
            Chunk chunk;
            {
                std::unique_lock<std::mutex> g(mu_);
                cv_.wait(g, [this] { return closing_ || !queue_.empty(); });
                if (queue_.empty()) return;  // closing, nothing left
                chunk = std::move(queue_.front());
                queue_.pop_front();
            }
            cv_.notify_all();
            emit_all(chunk);
            {
                std::lock_guard<std::mutex> g(mu_);
                spare_.push_back(std::move(chunk));
            }
        }
    }

    std::string path_;
    std::FILE* f_;
    bool threaded_;
    bool enabled_;
    std::int64_t count_ = 0;  // events framed (by the emitting thread only)
    Chunk cur_;               // records being filled by the caller
    Chunk out_;               // framed events being filled by the emitting thread
    std::vector<fcswarm_uav_truth_t> uav_scratch_;
    std::mutex mu_;
    std::condition_variable cv_;
    std::deque<Chunk> queue_;
    std::vector<Chunk> spare_;
    bool closing_ = false;
    std::atomic<bool> failed_{false};
    std::thread thread_;
    // authentication (authenticate(); LogChain): used by the emitting thread, but untagged_
    // and last_ts_ (the caller's)
    std::unique_ptr<LogChain> chain_;
    std::size_t hashed_ = 0;             // out_ bytes the chain has absorbed
    std::int64_t tags_ = 0;              // tag records framed
    std::int64_t untagged_events_ = 0;   // events framed since the last tag record
    bool untagged_ = false;              // records written since the last tag()
    std::int64_t last_ts_ = 0;
};
// FCS_LOG(log, FC_CH_TRUTH, fcswarm_truth_t, &msg, utime)
#define FCS_LOG(log, channel, type, ptr, ts) \
    (log).write_msg<type, type##_encoded_size, type##_encode>((channel), (ptr), (ts))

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
