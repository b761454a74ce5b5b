// [topology]: the edges of the communication graph read and checked against eq (14),
// Assumption 2 and Assumption 3 (SPEC sec 3). Internal to sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_TOPOLOGY_HPP
#define FCSWARM_SCENARIO_TOPOLOGY_HPP

#include <cstddef>
#include <map>
#include <vector>

#include "fcswarm/scenario.hpp"
#include "table.hpp"

namespace fcswarm::reader {

// A [[uav]] entry as the topology needs it.
struct UavEntry {
    Table table;
    int id;
    bool leader;
};

// topology.edges: each [receiver, sender(, weight)] of known ids, no duplicate, no
// follower hearing the target, no leader hearing a follower (the blocks of eq (14)).
// index: the position in uavs of each id.
std::vector<Edge> read_edges(const Table& topo, const std::map<int, std::size_t>& index,
                             const std::vector<UavEntry>& uavs);

// The topology checks of eq (14), Assumption 2 and Assumption 3 (SPEC sec 3).
void check_topology(const Table& topo, const std::vector<Edge>& edges, const std::vector<UavEntry>& uavs,
                    const std::map<int, std::size_t>& index);

}  // namespace fcswarm::reader

#endif
