// gen_vector: records the target comparison's test vector from an in-process SITL run of
// the canonical cubic scenario (sitl/scenarios/cubic.toml, SPEC sec 3, 4), wired exactly
// as the SITL wires it (tests/target/swarm.hpp):
//   each step k: every UAV's fc_sensors from plant.sensors(i) (float casts) and, for a
//   leader that hears it, target_at(cfg.target, t_k); every UAV gets its neighbours'
//   messages of step k-1; fc_controller_step; the commands go to plant.step().
// For three UAVs (1: leader hearing the target, 3: leader, 10: follower) it writes, over
// a few windows of steps (the start-up and both fault onsets), their inputs (input vector)
// and what this host build computed from them (reference); see fcvec.h for the format.
//
// Each window after step 0 starts from a snapshot of the whole controller state, and every
// step carries the dynamic part of the state before it (the target restarts each step from
// the host's state: the replay is open loop, and an open-loop sliding-mode controller is
// not contracting, so free-running copies drift apart from any last-bit difference). The
// generator proves the snapshots complete: it restores them into a struct filled with 0xff
// bytes (every float NaN) and requires that copy to compute bit-identical outputs, and it
// requires the constant part of every live controller never to change; a field missing
// from fcvec.c's lists fails here, not on the target.
//
// With the libm tape (libm_tape.h; this program is linked with --wrap for the module's
// libm functions) it also records, for every recorded step, each libm call's result and a
// hash of its arguments, so that the target can substitute the host's libm and check the
// rest of its arithmetic bit for bit.
//
// It also writes REFERENCE.bin.cmds, the recorded commands as text ("step id thrust alpha phi
// status saturated", floats as hex bits), which tests/target/sitl_crosscheck.py compares with
// those of a real SITL run (fcswarm-batch) of the same scenario file.
//
// usage: gen_vector SCENARIO.toml INPUT.bin REFERENCE.bin TAPE.bin
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fcswarm/plant.hpp"
#include "fcswarm/scenario.hpp"
#include "fcswarm/scenarios.hpp"
#include "fcswarm/target.hpp"
#include "fcvec.h"
#include "libm_tape.h"
#include "swarm.hpp"

using namespace fcswarm;
using fcswarm_target::v3;

namespace {

struct Window {
    std::uint32_t first, n;
};
// Start-up (saturation, largest transients), actuator faults from t = 60 s (step 6000),
// sensor faults from t = 120 s (step 12000). 1700 steps: the input vector (~2.2 kB per
// step with D1's message rates) must fit in SSRAM1's 4 MiB beside the code.
const std::array<Window, 3> kWindows{{{0, 400}, {5800, 800}, {11900, 500}}};
const std::array<int, 3> kRecorded{{1, 3, 10}};  // leader + target, leader, follower

// A growing byte stream written through fcvec's io functions.
struct Stream {
    std::vector<std::uint8_t> bytes;
    template <class F>
    void put(F&& f)
    {
        std::uint8_t tmp[4096];
        fcv_io io;
        fcv_io_writer(&io, tmp, sizeof tmp);
        f(&io);
        if (io.error) throw std::runtime_error("gen_vector: record larger than its buffer");
        bytes.insert(bytes.end(), tmp, tmp + io.pos);
    }
    void u8(std::uint8_t v) { put([&](fcv_io* io) { fcv_u8(io, &v); }); }
    void u16(std::uint16_t v) { put([&](fcv_io* io) { fcv_u16(io, &v); }); }
    void u32(std::uint32_t v) { put([&](fcv_io* io) { fcv_u32(io, &v); }); }
    void write(const std::string& path) const
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        if (!f) throw std::runtime_error("gen_vector: cannot write " + path);
    }
};

std::vector<std::uint8_t> bytes_of(fcv_output o)
{
    std::uint8_t tmp[1024];
    fcv_io io;
    fcv_io_writer(&io, tmp, sizeof tmp);
    fcv_output_io(&io, &o);
    return std::vector<std::uint8_t>(tmp, tmp + io.pos);
}

// Every byte of an output struct that the step writes must survive the (de)serialisation:
// `zeroed` is the struct as a step wrote it into zeros, `filled` the same step's output
// written into 0x55 bytes (bytes that differ were not written: padding, unused slots).
// A field the module writes and fcvec.c does not list keeps 0x55 after the round trip.
template <class T, class IO>
void check_complete(const char* what, const T& zeroed, const T& filled, IO io)
{
    std::uint8_t buf[4096];
    fcv_io w;
    fcv_io_writer(&w, buf, sizeof buf);
    T copy = zeroed;
    io(&w, &copy);
    T back;
    std::memset(&back, 0x55, sizeof back);
    fcv_io r;
    fcv_io_reader(&r, buf, w.pos);
    io(&r, &back);
    const auto* z = reinterpret_cast<const std::uint8_t*>(&zeroed);
    const auto* f = reinterpret_cast<const std::uint8_t*>(&filled);
    const auto* b = reinterpret_cast<const std::uint8_t*>(&back);
    for (std::size_t i = 0; i < sizeof(T); ++i)
        if (z[i] == f[i] && b[i] != z[i])
            throw std::runtime_error(std::string("byte ") + std::to_string(i) + " of " + what +
                                     " is written by the step but not serialised: a field "
                                     "missing from tests/target/fcvec.c");
}

int role_class(const fc_controller_params& p)
{
    if (p.role == FC_ROLE_FOLLOWER) return FCV_ROLE_FOLLOWER;
    return p.hears_target ? FCV_ROLE_LEADER_TARGET : FCV_ROLE_LEADER;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 5) {
        std::cerr << "usage: gen_vector SCENARIO.toml INPUT.bin REFERENCE.bin TAPE.bin\n";
        return 2;
    }
    try {
        const Scenario sc = load_scenario(argv[1]);
        const PlantConfig& cfg = sc.plant;
        Plant plant(cfg);
        const std::size_t n = plant.size();
        fcswarm_target::Swarm swarm(sc);
        std::vector<fc_controller_params>& params = swarm.params;
        std::vector<fc_controller>& ctl = swarm.ctl;
        const std::vector<std::size_t>& index_of = swarm.index_of;
        std::vector<fc_neighbour_msg> out(n);

        // The senders whose messages the recorded UAVs hear.
        std::vector<int> senders;
        for (int id : kRecorded) {
            const fc_controller_params& p = params[index_of[static_cast<std::size_t>(id)]];
            for (int j = 0; j < p.n_neighbours; ++j)
                if (std::find(senders.begin(), senders.end(), p.neighbour_ids[j]) == senders.end())
                    senders.push_back(p.neighbour_ids[j]);
        }
        std::sort(senders.begin(), senders.end());

        Stream in, ref, tape;
        std::string cmds;  // REFERENCE.cmds: the recorded commands as text, for the SITL cross-check
        in.u32(FCV_MAGIC_IN);
        in.u32(FCV_VERSION);
        in.u32(FC_MAX_NEIGHBOURS);
        in.u8(static_cast<std::uint8_t>(kRecorded.size()));
        for (int id : kRecorded) {
            fc_controller_params p = params[index_of[static_cast<std::size_t>(id)]];
            in.u8(static_cast<std::uint8_t>(role_class(p)));
            in.put([&](fcv_io* io) { fcv_params(io, &p); });
        }
        in.u8(static_cast<std::uint8_t>(senders.size()));
        for (int s : senders) in.u16(static_cast<std::uint16_t>(s));
        in.u8(static_cast<std::uint8_t>(kWindows.size()));
        std::uint32_t n_records = 0;
        for (const Window& w : kWindows) n_records += w.n * static_cast<std::uint32_t>(kRecorded.size());
        ref.u32(FCV_MAGIC_REF);
        ref.u32(FCV_VERSION);
        ref.u32(n_records);
        tape.u32(FCV_MAGIC_TAPE);
        tape.u32(FCV_VERSION);
        tape.u32(n_records);

        const std::uint32_t k_end = kWindows.back().first + kWindows.back().n;
        std::size_t wi = 0;
        std::array<fc_controller, kRecorded.size()> replica{};  // restored copies
        std::array<std::vector<std::uint8_t>, kRecorded.size()> const_part;
        for (std::size_t r = 0; r < kRecorded.size(); ++r) {
            std::uint8_t tmp[4096];
            fcv_io io;
            fcv_io_writer(&io, tmp, sizeof tmp);
            fcv_controller_const(&io, &ctl[index_of[static_cast<std::size_t>(kRecorded[r])]]);
            const_part[r].assign(tmp, tmp + io.pos);
        }
        std::vector<Eigen::Vector3d> commands(n);
        double form_err = 0.0;  // max over the leaders at the last step
        for (std::uint32_t k = 0; k < k_end; ++k) {
            const bool in_window = wi < kWindows.size() && k >= kWindows[wi].first;
            if (in_window && k == kWindows[wi].first) {
                const bool from_init = k == 0;
                in.u32(kWindows[wi].first);
                in.u32(kWindows[wi].n);
                in.u8(from_init ? 1 : 0);
                for (std::size_t r = 0; r < kRecorded.size(); ++r) {
                    const std::size_t i = index_of[static_cast<std::size_t>(kRecorded[r])];
                    std::memset(&replica[r], 0xff, sizeof replica[r]);
                    if (from_init) {
                        const Sensors s0 = plant.sensors(i);
                        fc_vec3 p0 = v3(s0.p), q0 = v3(s0.q);
                        in.put([&](fcv_io* io) { fcv_vec3(io, &p0); fcv_vec3(io, &q0); });
                        const fc_status st = fc_controller_init(&replica[r], &params[i], p0, q0);
                        ref.u8(static_cast<std::uint8_t>(st));
                    } else {
                        std::uint8_t tmp[4096];
                        fcv_io io;
                        fcv_io_writer(&io, tmp, sizeof tmp);
                        fcv_controller(&io, &ctl[i]);
                        if (io.error) throw std::runtime_error("snapshot buffer too small");
                        in.bytes.insert(in.bytes.end(), tmp, tmp + io.pos);
                        fcv_io rd;
                        fcv_io_reader(&rd, tmp, io.pos);
                        fcv_controller(&rd, &replica[r]);
                    }
                }
            }
            // Sensors of step k and the messages of step k - 1, for every UAV.
            std::vector<fc_sensors> sens(n);
            std::vector<std::vector<fc_neighbour_msg>> inbox(n);
            std::vector<std::vector<std::uint8_t>> inbox_idx(n);
            const Kinematics tgt = target_at(cfg.target, plant.time());
            for (std::size_t i = 0; i < n; ++i) {
                sens[i] = fcswarm_target::sensors_of(plant, i, k, params[i].hears_target, tgt);
                inbox[i] = swarm.inbox(i, k);
                for (const fc_neighbour_msg& m : inbox[i]) {
                    const auto it = std::find(senders.begin(), senders.end(), static_cast<int>(m.id));
                    inbox_idx[i].push_back(static_cast<std::uint8_t>(it - senders.begin()));
                }
            }
            if (in_window) {
                for (int s : senders) {
                    const std::uint8_t present = k > 0 ? 1 : 0;
                    in.u8(present);
                    if (present) {
                        fc_neighbour_msg m = swarm.prev[index_of[static_cast<std::size_t>(s)]];
                        in.put([&](fcv_io* io) { fcv_message(io, &m); });
                    }
                }
                for (std::size_t r = 0; r < kRecorded.size(); ++r) {
                    const std::size_t i = index_of[static_cast<std::size_t>(kRecorded[r])];
                    in.put([&](fcv_io* io) { fcv_sensors(io, &sens[i]); });
                    in.u8(static_cast<std::uint8_t>(inbox_idx[i].size()));
                    for (std::uint8_t x : inbox_idx[i]) in.u8(x);
                    // The state before the step: the target restarts every step from it.
                    std::uint8_t tmp[4096];
                    fcv_io io;
                    fcv_io_writer(&io, tmp, sizeof tmp);
                    fcv_controller_dyn(&io, &ctl[i]);
                    in.bytes.insert(in.bytes.end(), tmp, tmp + io.pos);
                    fcv_io rd;
                    fcv_io_reader(&rd, tmp, io.pos);
                    fcv_controller_dyn(&rd, &replica[r]);
                    // The constant part of a live controller never changes.
                    fcv_io_writer(&io, tmp, sizeof tmp);
                    fcv_controller_const(&io, &ctl[i]);
                    if (std::vector<std::uint8_t>(tmp, tmp + io.pos) != const_part[r]) {
                        std::cerr << "gen_vector: FAIL: UAV " << kRecorded[r] << " step " << k
                                  << ": a field of fcv_controller_const (tests/target/fcvec.c) "
                                     "changed: it belongs to fcv_controller_dyn\n";
                        return 1;
                    }
                }
            }
            form_err = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                fc_telemetry tel;
                std::memset(&tel, 0, sizeof tel);  // as fc_node_compute does
                const auto rit = std::find(kRecorded.begin(), kRecorded.end(), cfg.uavs[i].id);
                const bool recorded = in_window && rit != kRecorded.end();
                if (recorded) fcv_tape_record_begin();
                const fc_command cmd = fc_controller_step(&ctl[i], &sens[i], inbox[i].data(),
                                                          static_cast<int>(inbox[i].size()), &tel);
                if (recorded) {
                    int rc = 0;
                    tape.put([&](fcv_io* io) { rc = fcv_tape_record_end(io); });
                    if (rc != 0) throw std::runtime_error("more libm calls in one step than the tape holds");
                }
                fc_controller_message(&ctl[i], &out[i]);
                commands[i] = Eigen::Vector3d(cmd.thrust, cmd.alpha, cmd.phi);
                if (recorded) {
                    const std::size_t r = static_cast<std::size_t>(rit - kRecorded.begin());
                    fcv_output live{cmd, tel, out[i]};
                    fcv_output rep;
                    std::memset(&rep, 0x55, sizeof rep);  // see check_complete
                    rep.cmd = fc_controller_step(&replica[r], &sens[i], inbox[i].data(),
                                                 static_cast<int>(inbox[i].size()), &rep.tel);
                    fc_controller_message(&replica[r], &rep.msg);
                    check_complete("fc_telemetry", tel, rep.tel, fcv_telemetry);
                    check_complete("fc_neighbour_msg", out[i], rep.msg, fcv_message);
                    if (bytes_of(live) != bytes_of(rep)) {
                        std::cerr << "gen_vector: FAIL: UAV " << cfg.uavs[i].id << " step " << k
                                  << ": the restored snapshot computes other outputs than the live "
                                     "controller (a state field missing from tests/target/fcvec.c?)\n";
                        return 1;
                    }
                    ref.put([&](fcv_io* io) { fcv_output_io(io, &live); });
                    char line[128];
                    std::uint32_t b[3];
                    std::memcpy(&b[0], &cmd.thrust, 4);
                    std::memcpy(&b[1], &cmd.alpha, 4);
                    std::memcpy(&b[2], &cmd.phi, 4);
                    std::snprintf(line, sizeof line, "%u %d %08x %08x %08x %d %u\n", k, cfg.uavs[i].id,
                                  b[0], b[1], b[2], static_cast<int>(tel.status), tel.saturated);
                    cmds += line;
                }
                if (cfg.uavs[i].is_leader) {
                    const Kinematics h = formation_at(cfg.uavs[i].formation, true, plant.time());
                    form_err = std::max(form_err, (plant.state(i).p - tgt.p - h.p).norm());
                }
            }
            swarm.prev = out;
            plant.step(commands);
            if (in_window && k + 1 == kWindows[wi].first + kWindows[wi].n) ++wi;
        }
        in.write(argv[2]);
        ref.write(argv[3]);
        tape.write(argv[4]);
        {
            std::ofstream f(std::string(argv[3]) + ".cmds");
            f << cmds;
            if (!f) throw std::runtime_error(std::string("gen_vector: cannot write ") + argv[3] + ".cmds");
        }
        std::printf("gen_vector: %s (%s), UAVs 1 (leader, target), 3 (leader), 10 (follower); "
                    "windows", sc.name.c_str(), argv[1]);
        for (const Window& w : kWindows) std::printf(" [%u, %u)", w.first, w.first + w.n);
        std::printf(" = %u steps each\n", n_records / static_cast<std::uint32_t>(kRecorded.size()));
        std::printf("gen_vector: input %zu bytes, reference %zu bytes, libm tape %zu bytes (%u "
                    "records); every snapshot restores bit-identically; leaders' formation error at "
                    "step %u: %.2f m\n",
                    in.bytes.size(), ref.bytes.size(), tape.bytes.size(), n_records, k_end - 1, form_err);
    } catch (const std::exception& e) {
        std::cerr << "gen_vector: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
