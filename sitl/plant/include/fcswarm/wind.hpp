// Wind along the flight path, eq (5) with SPEC E10: V_w = V_w,norm + V_w,tan.
#ifndef FCSWARM_WIND_HPP
#define FCSWARM_WIND_HPP

#include <cstdint>

#include "fcswarm/rng.hpp"

namespace fcswarm {

// V_w,norm = shear_log * V_m * log10(max(y, min_altitude)) + shear_offset * V_m   (eq 5)
// V_w,tan ~ N(0, (gust_std_ratio * V_m)^2), one draw per UAV per plant step.
struct WindConfig {
    bool shear_enabled = true;
    bool gust_enabled = true;
    double mean_speed = 4.0;       // V_m [m/s]
    double shear_log = 0.215;      // coefficient of V_m lg y
    double shear_offset = 0.285;   // coefficient of V_m
    double min_altitude = 1.0;     // [m], lg(max(y, this)) (E10)
    double gust_std_ratio = 0.09;  // gust standard deviation / V_m
};

// Eq (5): the shear at altitude y [m]; 0 when shear is off.
double wind_shear(const WindConfig& w, double altitude);

// Standard deviation of the gust [m/s]; 0 when gusts are off.
double gust_std(const WindConfig& w);

// The gust source of one UAV: stream kStreamGust of (scenario seed, UAV id).
class GustSource {
public:
    GustSource(const WindConfig& w, std::uint64_t seed, int uav_id);
    // Next gust sample [m/s]; with gusts off returns 0 and draws nothing.
    double draw();

private:
    Rng rng_;
    double std_;
};

}  // namespace fcswarm

#endif
