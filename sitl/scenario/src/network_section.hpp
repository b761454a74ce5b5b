// [network] (sitl/scenario/README.md, "[network]"): the link model, outages and crashes.
// Read after the UAVs, the topology and the controllers, which its rules refer to.
// Internal to sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_NETWORK_SECTION_HPP
#define FCSWARM_SCENARIO_NETWORK_SECTION_HPP

#include <cstddef>
#include <map>

#include "fcswarm/network.hpp"
#include "fcswarm/scenario.hpp"
#include "table.hpp"

namespace fcswarm::reader {

// net: the [network] table of sc (index: the position of each UAV id).
NetworkSettings read_network(const Table& net, const Scenario& sc, const std::map<int, std::size_t>& index);

}  // namespace fcswarm::reader

#endif
