// Wind shear of eq (5) and the Gaussian gust of sec 2.2 (SPEC E10).
#include "fcswarm/wind.hpp"

#include <algorithm>
#include <cmath>

namespace fcswarm {

double wind_shear(const WindConfig& w, double altitude)
{
    if (!w.shear_enabled) return 0.0;
    const double y = std::max(altitude, w.min_altitude);
    return w.shear_log * w.mean_speed * std::log10(y) + w.shear_offset * w.mean_speed;
}

double gust_std(const WindConfig& w) { return w.gust_enabled ? w.gust_std_ratio * w.mean_speed : 0.0; }

GustSource::GustSource(const WindConfig& w, std::uint64_t seed, int uav_id)
    : rng_(seed, static_cast<std::uint64_t>(uav_id), kStreamGust), std_(gust_std(w))
{
}

double GustSource::draw() { return std_ > 0.0 ? std_ * rng_.normal() : 0.0; }

}  // namespace fcswarm
