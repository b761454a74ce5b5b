// [topology] (topology.hpp).
#include "topology.hpp"

#include <cstdint>
#include <set>
#include <string>
#include <utility>

#include "fc_controller.h"

namespace fcswarm::reader {

namespace {

using Index = std::map<int, std::size_t>;

// edges[k] = [receiver, sender(, weight)]: its shape, the ids as ids, the weight > 0.
Edge read_edge(const Table& topo, const std::string& key, const toml::node& n)
{
    const char* shape = "must be [receiver, sender] or [receiver, sender, weight]";
    if (!n.is_array()) topo.fail_at(key, std::string(shape) + ", got " + type_name(n), &n);
    const toml::array& e = *n.as_array();
    if (e.size() != 2 && e.size() != 3)
        topo.fail_at(key, std::string(shape) + ", got " + std::to_string(e.size()) + " entries", &n);
    Edge edge;
    for (std::size_t j = 0; j < 2; ++j) {
        const toml::node& v = e[j];
        if (!v.is_integer())
            topo.fail_at(key, std::string(j == 0 ? "receiver" : "sender") + " must be an integer id, got " +
                                  type_name(v),
                         &n);
        const std::int64_t id = *v.value_exact<std::int64_t>();
        if (id < 0 || id > 65535)
            topo.fail_at(key, std::string(j == 0 ? "receiver" : "sender") + " " + std::to_string(id) +
                                  " is not an id (0 = target, 1..65535 = UAVs)",
                         &n);
        (j == 0 ? edge.receiver : edge.sender) = static_cast<int>(id);
    }
    if (e.size() == 3) {
        const toml::node& w = e[2];
        if (!w.is_number()) topo.fail_at(key, "weight must be a number, got " + type_name(w), &n);
        edge.weight = w.is_integer() ? static_cast<double>(*w.value_exact<std::int64_t>()) : *w.value_exact<double>();
        if (!std::isfinite(edge.weight) || !(edge.weight > 0.0))
            topo.fail_at(key, "weight must be a finite number > 0, got " + num(edge.weight), &n);
    }
    return edge;
}

// An edge between UAVs of the file (or from the target), no loop, no duplicate (seen: the
// edges so far), in a block of eq (14).
void check_edge(const Table& topo, const std::string& key, const toml::node& n, const Edge& edge,
                const Index& index, const std::vector<UavEntry>& uavs, std::set<std::pair<int, int>>& seen)
{
    if (edge.receiver == 0)
        topo.fail_at(key, "receiver 0 is the target, which hears nobody", &n);
    if (!index.count(edge.receiver))
        topo.fail_at(key, "receiver " + std::to_string(edge.receiver) + " is not the id of any [[uav]]", &n);
    if (edge.sender != 0 && !index.count(edge.sender))
        topo.fail_at(key, "sender " + std::to_string(edge.sender) + " is not the id of any [[uav]] (nor 0, the target)",
                     &n);
    if (edge.sender == edge.receiver)
        topo.fail_at(key, "UAV " + std::to_string(edge.receiver) + " hears itself", &n);
    if (!seen.insert({edge.receiver, edge.sender}).second)
        topo.fail_at(key, "duplicate edge: " + std::to_string(edge.receiver) + " already hears " +
                              std::to_string(edge.sender),
                     &n);
    const bool rl = uavs[index.at(edge.receiver)].leader;
    if (!rl && edge.sender == 0)
        topo.fail_at(key, "follower " + std::to_string(edge.receiver) +
                              " hears the target (sender 0): only leaders may (L_0l of eq (14))",
                     &n);
    if (rl && edge.sender != 0 && !uavs[index.at(edge.sender)].leader)
        topo.fail_at(key, "leader " + std::to_string(edge.receiver) + " hears follower " +
                              std::to_string(edge.sender) + ": eq (14) has no follower-to-leader block",
                     &n);
}

using Hears = std::vector<std::map<int, double>>;  // hears[i]: the ids UAV i hears (0 = target), their weights

void check_neighbour_counts(const Table& topo, const Hears& hears, const std::vector<UavEntry>& uavs)
{
    for (std::size_t i = 0; i < uavs.size(); ++i) {
        const std::size_t count = hears[i].size() - hears[i].count(0);
        if (count > static_cast<std::size_t>(FC_MAX_NEIGHBOURS))
            topo.fail("edges", "UAV " + std::to_string(uavs[i].id) + " hears " + std::to_string(count) +
                                   " neighbours, more than FC_MAX_NEIGHBOURS = " + std::to_string(FC_MAX_NEIGHBOURS));
    }
}

// Assumption 3 (second half): leader-leader and follower-follower edges go both ways, with
// one weight (the leaders' and the followers' graphs are undirected).
void check_undirected(const Table& topo, const std::vector<Edge>& edges, const Hears& hears,
                      const std::vector<UavEntry>& uavs, const Index& index)
{
    auto is_leader = [&](int id) { return uavs[index.at(id)].leader; };
    for (const Edge& e : edges) {
        if (e.sender == 0 || is_leader(e.receiver) != is_leader(e.sender)) continue;
        const char* kind = is_leader(e.receiver) ? "leader" : "follower";
        const auto& back = hears[index.at(e.sender)];
        const auto it = back.find(e.receiver);
        if (it == back.end())
            topo.fail_here(std::string("Assumption 3 violated: ") + kind + " " + std::to_string(e.receiver) +
                           " hears " + kind + " " + std::to_string(e.sender) + " but " + std::to_string(e.sender) +
                           " does not hear " + std::to_string(e.receiver) + " (" + kind + "-" + kind +
                           " edges must be bidirectional)");
        if (it->second != e.weight)
            topo.fail_here(std::string("Assumption 3 violated: ") + kind + " edge " + std::to_string(e.receiver) +
                           "-" + std::to_string(e.sender) + " has weight " + num(e.weight) + " one way and " +
                           num(it->second) + " the other (" + kind + "-" + kind + " edges must be undirected)");
    }
}

// Assumption 2: every leader is reachable from the target through target->leader and
// leader->leader edges. Assumption 3: every follower is reachable from some leader.
// Information flows sender -> receiver.
void check_reachable(const Table& topo, const std::vector<Edge>& edges, const std::vector<UavEntry>& uavs,
                     const Index& index)
{
    auto is_leader = [&](int id) { return uavs[index.at(id)].leader; };
    auto reach = [&](std::set<int> frontier, bool into_leaders) {
        std::set<int> seen = frontier;
        while (!frontier.empty()) {
            std::set<int> next;
            for (const Edge& e : edges)
                if (seen.count(e.sender) && !seen.count(e.receiver) && is_leader(e.receiver) == into_leaders) {
                    seen.insert(e.receiver);
                    next.insert(e.receiver);
                }
            frontier = std::move(next);
        }
        return seen;
    };
    const std::set<int> from_target = reach({0}, true);
    for (const UavEntry& u : uavs)
        if (u.leader && !from_target.count(u.id))
            topo.fail_here("Assumption 2 violated: leader " + std::to_string(u.id) +
                           " is not reachable from the target (no path target -> leaders -> " +
                           std::to_string(u.id) + ")");
    std::set<int> leaders;
    for (const UavEntry& u : uavs)
        if (u.leader) leaders.insert(u.id);
    const std::set<int> from_leaders = reach(leaders, false);
    for (const UavEntry& u : uavs)
        if (!u.leader && !from_leaders.count(u.id))
            topo.fail_here("Assumption 3 violated: follower " + std::to_string(u.id) +
                           " is not reachable from any leader");
}

}  // namespace

std::vector<Edge> read_edges(const Table& topo, const std::map<int, std::size_t>& index,
                             const std::vector<UavEntry>& uavs)
{
    const toml::array& a = topo.array("edges");
    std::vector<Edge> edges;
    std::set<std::pair<int, int>> seen;
    for (std::size_t k = 0; k < a.size(); ++k) {
        const std::string key = "edges[" + std::to_string(k) + "]";
        const Edge edge = read_edge(topo, key, a[k]);
        check_edge(topo, key, a[k], edge, index, uavs, seen);
        edges.push_back(edge);
    }
    return edges;
}

void check_topology(const Table& topo, const std::vector<Edge>& edges, const std::vector<UavEntry>& uavs,
                    const std::map<int, std::size_t>& index)
{
    Hears hears(uavs.size());
    for (const Edge& e : edges) hears[index.at(e.receiver)][e.sender] = e.weight;
    check_neighbour_counts(topo, hears, uavs);
    check_undirected(topo, edges, hears, uavs, index);
    check_reachable(topo, edges, uavs, index);
}

}  // namespace fcswarm::reader
