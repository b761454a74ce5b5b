// The canonical scenarios of SPEC sec 4 as plant configurations (sec 4.1, Tables 2-4).
#ifndef FCSWARM_SCENARIOS_HPP
#define FCSWARM_SCENARIOS_HPP

#include <array>

#include <Eigen/Core>

#include "fcswarm/plant.hpp"

namespace fcswarm {

constexpr int kCanonicalUavs = 12;    // ids 1..12
constexpr int kCanonicalLeaders = 8;  // ids 1..8; 9..12 are followers

// p_i(0) of sec 4.1, index i - 1.
const std::array<Eigen::Vector3d, kCanonicalUavs>& canonical_initial_positions();

// Table 3 schedules (all UAVs): actuator from 60 s, lambda 1.5, eta_min (0.7, 0.75, 0.75),
// bias (-5 N, 0.5 deg, 5 deg); sensor from 120 s, lambda 1, eta_min (0.8, 0.8), bias (5, 5) deg.
std::array<FaultSchedule, 3> table3_actuator_faults();
std::array<FaultSchedule, 2> table3_sensor_faults();

// 12 UAVs (Table 2 airframes, sec 4.1 limits and initial states, V = 20 m/s, theta =
// psi = 0), Table 3 faults, wind eq (5) with V_m = 4 m/s, sec 4.1 disturbance,
// dt = 0.01 s, 1 sub-step, seed 1, and Table 4's target and rings (with E2, E3).
PlantConfig canonical_cubic_config();
PlantConfig canonical_planar_config();

// Switch every UAV's fault schedules on or off.
void set_faults_enabled(PlantConfig& cfg, bool enabled);

}  // namespace fcswarm

#endif
