// The [network] section of a scenario: the radio between the UAVs (loss, latency,
// outages) and crashes of their flight computers. The world, not the controller
// ([controller.comms] holds the controller's own settings). Schema and rules:
// sitl/scenario/README.md, section "[network]"; the model itself (what each field does
// to a message): sitl/common/fc_netmodel.h.
#ifndef FCSWARM_NETWORK_HPP
#define FCSWARM_NETWORK_HPP

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fcswarm {

// Limits of the model (fc_netmodel.h: FC_NET_MAX_LATENCY_STEPS, FC_NET_MAX_OUTAGES,
// FC_NET_MAX_CRASHES; sitl/common/swarm_step.cpp checks that they agree).
constexpr int kMaxLatencySteps = 60;
constexpr std::size_t kMaxNetworkEvents = 64;

struct NetworkOutage {
    int uav = 0;   // the UAV whose links are down (or the sender, with peer)
    int peer = 0;  // 0: every link to and from uav; else only the directed link uav -> peer
    double from_s = 0.0, to_s = 0.0;  // messages sent at from_s <= t < to_s are lost
};

struct NetworkCrash {
    int uav = 0;
    double at_s = 0.0;       // the flight computer stops (step round(at_s / dt))
    double restart_s = 0.0;  // and boots again with a fresh controller state
};

struct NetworkSettings {
    std::uint64_t seed = 0;   // independent of run.seed
    double loss_prob = 0.0;   // per message and directed link
    double burst_len_s = 0.0; // mean loss-burst length (Gilbert-Elliott); 0: independent losses
    double delay_s = 0.0;     // latency added to every neighbour message
    double jitter_s = 0.0;    // extra latency, uniform in [0, jitter_s]
    std::vector<NetworkOutage> outages;
    std::vector<NetworkCrash> crashes;
};

}  // namespace fcswarm

#endif
