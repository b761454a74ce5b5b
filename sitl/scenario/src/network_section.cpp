// [network] (network_section.hpp).
#include "network_section.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "schema.hpp"

namespace fcswarm::reader {

namespace {

using Index = std::map<int, std::size_t>;

// An id of key that names a [[uav]] of the file.
int known_uav(const Table& t, const std::string& key, const Index& index)
{
    const int id = static_cast<int>(t.integer(key, 1, 65535));
    if (!index.count(id)) t.fail(key, std::to_string(id) + " is not the id of any [[uav]]");
    return id;
}

// The link model: losses (independent or in bursts), delay and jitter, each within what
// the steps dt_s and the controllers' max_neighbour_age allow.
void read_links(const Table& net, const Scenario& sc, NetworkSettings& n)
{
    const double dt = sc.dt_s;
    n.seed = static_cast<std::uint64_t>(net.opt_integer("seed", 0, std::numeric_limits<std::int64_t>::max()).value_or(0));
    n.loss_prob = net.number_or("loss_prob", 0.0, closed(0.0, 1.0));
    n.burst_len_s = net.number_or("burst_len_s", 0.0, kNonNegative);
    n.delay_s = net.number_or("delay_s", 0.0, kNonNegative);
    n.jitter_s = net.number_or("jitter_s", 0.0, kNonNegative);
    if (n.burst_len_s > 0.0) {
        if (n.burst_len_s < dt)
            net.fail("burst_len_s", "must be 0 (independent losses) or >= dt_s = " + num(dt) + ", got " + num(n.burst_len_s));
        // Gilbert-Elliott: leaving a burst has probability r = dt / burst_len_s, entering one
        // r p / (1 - p); both must be probabilities
        const double enter = n.loss_prob < 1.0 ? dt / n.burst_len_s * n.loss_prob / (1.0 - n.loss_prob) : 2.0;
        if (enter > 1.0)
            net.fail("loss_prob", "is too high for burst_len_s = " + num(n.burst_len_s) +
                                      " s: bursts that long cannot lose a fraction " + num(n.loss_prob) +
                                      " (need loss_prob <= burst_len_s / (burst_len_s + dt_s))");
    }
    const double latency_steps = (n.delay_s + n.jitter_s) / dt;
    if (latency_steps > static_cast<double>(kMaxLatencySteps))
        net.fail("delay_s", "delay_s + jitter_s = " + num(n.delay_s + n.jitter_s) + " s is " + num(latency_steps) +
                                " steps; at most " + std::to_string(kMaxLatencySteps) + " steps can be in flight");
    if (!sc.controllers.empty()) {
        const double max_age = static_cast<double>(sc.controllers[0].max_neighbour_age);
        if (std::ceil(latency_steps - 1e-9) > max_age)
            net.fail(n.jitter_s > 0.0 ? "jitter_s" : "delay_s",
                     "delay_s + jitter_s = " + num(n.delay_s + n.jitter_s) + " s reaches " +
                         num(std::ceil(latency_steps - 1e-9)) +
                         " steps, more than controller.comms.max_neighbour_age_steps = " + num(max_age) +
                         ": such messages would be too old to use");
    }
}

// The array of [[network.KEY]] tables (nullptr when there is none), at most
// kMaxNetworkEvents of them (plural: what a message calls them).
const toml::array* event_tables(const Table& net, const char* key, const char* plural)
{
    const toml::array* a = net.opt_array(key);
    if (a != nullptr && a->size() > kMaxNetworkEvents)
        net.fail(key, "at most " + std::to_string(kMaxNetworkEvents) + " " + plural + ", got " + std::to_string(a->size()));
    return a;
}

// [[network.outage]]: a UAV's inbound link (from one peer, or from all) down for a while.
void read_outages(const Table& net, const Scenario& sc, const Index& index, NetworkSettings& n)
{
    const toml::array* a = event_tables(net, "outage", "outages");
    if (a == nullptr) return;
    for (std::size_t i = 0; i < a->size(); ++i) {
        const Table t = net.element_table("outage", *a, i, kOutageKeys);
        NetworkOutage o;
        o.uav = known_uav(t, "uav", index);
        if (t.has("peer")) {
            o.peer = known_uav(t, "peer", index);
            const fc_controller_params& rp = sc.controllers[index.at(o.peer)];
            bool hears = false;
            for (int j = 0; j < rp.n_neighbours; ++j) hears = hears || rp.neighbour_ids[j] == o.uav;
            if (!hears)
                t.fail("peer", "UAV " + std::to_string(o.peer) + " does not hear UAV " + std::to_string(o.uav) +
                                   ": there is no link " + std::to_string(o.uav) + " -> " + std::to_string(o.peer));
        }
        o.from_s = t.number("from_s", kNonNegative);
        o.to_s = t.number("to_s", kNonNegative);
        if (!(o.to_s > o.from_s))
            t.fail("to_s", "must be after from_s = " + num(o.from_s) + ", got " + num(o.to_s));
        n.outages.push_back(o);
    }
}

// [[network.crash]]: a UAV's process killed at at_s and restarted at restart_s, within the
// run, not while it is down from another crash.
void read_crashes(const Table& net, const Scenario& sc, const Index& index, NetworkSettings& n)
{
    const toml::array* a = event_tables(net, "crash", "crashes");
    if (a == nullptr) return;
    const double dt = sc.dt_s;
    for (std::size_t i = 0; i < a->size(); ++i) {
        const Table t = net.element_table("crash", *a, i, kCrashKeys);
        NetworkCrash c;
        c.uav = known_uav(t, "uav", index);
        c.at_s = t.number("at_s", kPositive);
        c.restart_s = t.number("restart_s", kPositive);
        const std::int64_t at = std::llround(c.at_s / dt), restart = std::llround(c.restart_s / dt);
        if (at < 1) t.fail("at_s", "must be at least one step dt_s = " + num(dt) + " after the start, got " + num(c.at_s));
        if (restart <= at)
            t.fail("restart_s", "must be at least one step after at_s = " + num(c.at_s) + ", got " + num(c.restart_s));
        if (restart >= sc.n_steps)
            t.fail("restart_s", "must be before the end of the run (duration_s = " + num(sc.duration_s) + "), got " +
                                    num(c.restart_s));
        for (std::size_t j = 0; j < n.crashes.size(); ++j) {
            const NetworkCrash& o = n.crashes[j];
            if (o.uav == c.uav && std::llround(o.at_s / dt) <= restart && at <= std::llround(o.restart_s / dt))
                t.fail("at_s", "UAV " + std::to_string(c.uav) + " is still down (or just restarting) from crash[" +
                                   std::to_string(j) + "]");
        }
        n.crashes.push_back(c);
    }
}

}  // namespace

NetworkSettings read_network(const Table& net, const Scenario& sc, const std::map<int, std::size_t>& index)
{
    NetworkSettings n;
    read_links(net, sc, n);
    read_outages(net, sc, index, n);
    read_crashes(net, sc, index, n);
    return n;
}

}  // namespace fcswarm::reader
