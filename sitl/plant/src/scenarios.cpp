// Canonical cubic and planar scenarios (SPEC sec 4; paper sec 4.1, Tables 2-4).
#include "fcswarm/scenarios.hpp"

namespace fcswarm {

const std::array<Eigen::Vector3d, kCanonicalUavs>& canonical_initial_positions()
{
    static const std::array<Eigen::Vector3d, kCanonicalUavs> p0 = {{
        {-151.0, 11.0, 1747.0}, {-1271.0, 11.0, 1677.0}, {-1216.0, 24.0, 830.0}, {-509.0, 27.0, 957.0},
        {-371.0, 24.0, 1485.0}, {-920.0, 29.0, 1482.0},  {-1148.0, 29.0, 865.0}, {-478.0, 30.0, 1184.0},
        {-915.0, 23.0, 1329.0}, {-528.0, 11.0, 1141.0},  {-628.0, 22.0, 1498.0}, {-923.0, 17.0, 1359.0},
    }};
    return p0;
}

namespace {

FaultSchedule schedule(double onset, double rate, double eta_min, double bias)
{
    FaultSchedule f;
    f.enabled = true;
    f.onset = onset;
    f.rate = rate;
    f.eta_min = eta_min;
    f.bias = bias;
    return f;
}

// Everything but the target and the formation rings.
PlantConfig canonical_common()
{
    PlantConfig cfg;
    cfg.dt = 0.01;
    cfg.substeps = 1;
    cfg.seed = 1;
    for (int id = 1; id <= kCanonicalUavs; ++id) {
        UavConfig u;
        u.id = id;
        u.is_leader = id <= kCanonicalLeaders;
        u.initial.p = canonical_initial_positions()[static_cast<std::size_t>(id - 1)];
        u.initial.V = 20.0;
        u.initial.theta = 0.0;
        u.initial.psi = 0.0;
        u.actuator_faults = table3_actuator_faults();
        u.sensor_faults = table3_sensor_faults();
        cfg.uavs.push_back(u);
    }
    return cfg;
}

}  // namespace

std::array<FaultSchedule, 3> table3_actuator_faults()
{
    return {schedule(60.0, 1.5, 0.7, -5.0), schedule(60.0, 1.5, 0.75, deg(0.5)), schedule(60.0, 1.5, 0.75, deg(5.0))};
}

std::array<FaultSchedule, 2> table3_sensor_faults()
{
    return {schedule(120.0, 1.0, 0.8, deg(5.0)), schedule(120.0, 1.0, 0.8, deg(5.0))};
}

PlantConfig canonical_cubic_config()
{
    PlantConfig cfg = canonical_common();
    // x0 = 1500 sin(0.02t - pi/6), y0 = 50 + t, z0 = 1500 cos(0.02t - pi/6)   (Table 4, E2)
    cfg.target.axis[0] = TargetAxis{0.0, 0.0, 1500.0, 0.0, 0.02, -kPi / 6.0};
    cfg.target.axis[1] = TargetAxis{50.0, 1.0, 0.0, 0.0, 0.0, 0.0};
    cfg.target.axis[2] = TargetAxis{0.0, 0.0, 0.0, 1500.0, 0.02, -kPi / 6.0};
    for (UavConfig& u : cfg.uavs)
        if (u.is_leader)  // h_i = [500 cos(0.02t + (2i-1)pi/4), +-25, 500 sin(...)]
            u.formation = FormationRing{500.0, 0.02, (2.0 * u.id - 1.0) * kPi / 4.0, u.id <= 4 ? 25.0 : -25.0};
    return cfg;
}

PlantConfig canonical_planar_config()
{
    PlantConfig cfg = canonical_common();
    // x0 = 600 sin(0.05t - pi/2) + 8t, y0 = 0, z0 = 600 cos(0.05t - pi/2) - 8t + 1500   (Table 4)
    cfg.target.axis[0] = TargetAxis{0.0, 8.0, 600.0, 0.0, 0.05, -kPi / 2.0};
    cfg.target.axis[1] = TargetAxis{};
    cfg.target.axis[2] = TargetAxis{1500.0, -8.0, 0.0, 600.0, 0.05, -kPi / 2.0};
    for (UavConfig& u : cfg.uavs)
        if (u.is_leader)  // octagon, E3: h_i = [400 cos(0.02t + pi/2 + (i-1)pi/4), 50, 400 sin(...)]
            u.formation = FormationRing{400.0, 0.02, kPi / 2.0 + (u.id - 1.0) * kPi / 4.0, 50.0};
    return cfg;
}

void set_faults_enabled(PlantConfig& cfg, bool enabled)
{
    for (UavConfig& u : cfg.uavs) {
        for (FaultSchedule& f : u.actuator_faults) f.enabled = enabled;
        for (FaultSchedule& f : u.sensor_faults) f.enabled = enabled;
    }
}

}  // namespace fcswarm
