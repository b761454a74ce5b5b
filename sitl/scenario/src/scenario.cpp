// Scenario file loader: TOML (toml++) -> PlantConfig + one fc_controller_params per UAV.
// The schema is in sitl/scenario/README.md; every refusal is a ScenarioError
// "file:key: message".
#include "fcswarm/scenario.hpp"
#include "limits.hpp"

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "fcswarm/dynamics.hpp"
#include "fcswarm/units.hpp"

namespace fcswarm {

// ---------------------------------------------------------------------------------------
// ScenarioError, small public helpers

namespace {

std::string compose(const std::string& file, const std::string& key, const std::string& message,
                    std::uint32_t line, std::uint32_t column)
{
    if (!key.empty()) return file + ":" + key + ": " + message;
    if (line > 0) return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
    return file + ": " + message;
}

}  // namespace

ScenarioError::ScenarioError(const std::string& file, const std::string& key, const std::string& message,
                             std::uint32_t line, std::uint32_t column)
    : std::runtime_error(compose(file, key, message, line, column)),
      file_(file),
      key_(key),
      message_(message),
      line_(line),
      column_(column)
{
}

std::size_t Scenario::index_of(int id) const
{
    for (std::size_t i = 0; i < plant.uavs.size(); ++i)
        if (plant.uavs[i].id == id) return i;
    throw std::out_of_range("scenario " + name + " has no UAV with id " + std::to_string(id));
}

void controller_initial_state(const UavConfig& u, fc_vec3& p0, fc_vec3& q0)
{
    const Eigen::Vector3d q = earth_velocity(u.initial.V, u.initial.theta, u.initial.psi);
    for (int j = 0; j < 3; ++j) {
        p0.v[j] = static_cast<float>(u.initial.p[j]);
        q0.v[j] = static_cast<float>(q[j]);
    }
}

const char* role_name(fc_role r) { return r == FC_ROLE_LEADER ? "leader" : "follower"; }
const char* preset_name(ControllerPreset p) { return p == ControllerPreset::Default ? "default" : "literal"; }
const char* on_timeout_name(OnTimeout t) { return t == OnTimeout::Stop ? "stop" : "hold"; }

namespace {

// ---------------------------------------------------------------------------------------
// Formatting

// Shortest decimal that reads back as v (as a double, or as a float for the
// single-precision controller parameters).
template <typename T>
std::string shortest(T v)
{
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}
std::string num(double v) { return shortest(v); }
std::string num(float v) { return shortest(v); }

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::string type_name(const toml::node& n)
{
    switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
    }
}

// `must be "a" or "b"` / `must be "a", "b" or "c"`
std::string one_of(const std::vector<std::string>& names)
{
    std::string s = "must be ";
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
        s += quoted(names[i]);
    }
    return s;
}

std::string join(const std::vector<std::string>& v)
{
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
}

// ---------------------------------------------------------------------------------------
// Angle conversion. Two forms, both within one ulp of d pi / 180:
//  - deg(d) = d * (pi/180) (units.hpp), for limits, biases, attitudes;
//  - phase_rad(d) = (d / 180) * pi, for the phases of periodic functions, because it
//    reproduces bit for bit the canonical configurations' -pi/6, (2i - 1) pi/4,
//    pi/2 + (i - 1) pi/4 (deg() does not for 495 and 675 degrees).
double phase_rad(double degrees) { return degrees / 180.0 * kPi; }

// ---------------------------------------------------------------------------------------
// Value ranges

struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_incl = true;
    bool hi_incl = true;

    bool contains(double v) const
    {
        return (lo_incl ? v >= lo : v > lo) && (hi_incl ? v <= hi : v < hi);
    }
    std::string describe() const
    {
        const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
        if (lo_inf && hi_inf) return "finite";
        if (hi_inf) return std::string(lo_incl ? ">= " : "> ") + num(lo);
        if (lo_inf) return std::string(hi_incl ? "<= " : "< ") + num(hi);
        return "in " + std::string(lo_incl ? "[" : "(") + num(lo) + ", " + num(hi) + (hi_incl ? "]" : ")");
    }
};

const Range kAny{};
const Range kPositive{0.0, std::numeric_limits<double>::infinity(), false, true};
const Range kNonNegative{0.0, std::numeric_limits<double>::infinity(), true, true};
Range open(double lo, double hi) { return Range{lo, hi, false, false}; }
Range closed(double lo, double hi) { return Range{lo, hi, true, true}; }
Range half_open(double lo, double hi) { return Range{lo, hi, false, true}; }  // (lo, hi]

// ---------------------------------------------------------------------------------------
// A table of the file being read: known keys checked on construction, typed getters.

class Table {
public:
    Table(const std::string& file, const toml::table& t, std::string path, std::vector<std::string> known)
        : file_(&file), t_(&t), path_(std::move(path)), known_(std::move(known))
    {
        const toml::node* worst = nullptr;
        std::string worst_key;
        for (auto&& [k, v] : t) {
            const std::string key(k.str());
            if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
            if (worst == nullptr || v.source().begin.line < worst->source().begin.line) {
                worst = &v;
                worst_key = key;
            }
        }
        if (worst != nullptr)
            fail_at(worst_key, "unknown key (known here: " + join(known_) + ")", worst);
    }

    const std::string& path() const { return path_; }
    const std::string& file() const { return *file_; }
    std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    std::uint32_t line() const { return t_->source().begin.line; }
    const toml::node* get(const std::string& key) const { return t_->get(key); }
    bool has(const std::string& key) const { return get(key) != nullptr; }

    [[noreturn]] void fail_at(const std::string& key, const std::string& msg, const toml::node* n) const
    {
        const std::uint32_t ln = n != nullptr ? n->source().begin.line : line();
        throw ScenarioError(*file_, key_path(key), ln > 0 ? msg + " (line " + std::to_string(ln) + ")" : msg, ln);
    }
    [[noreturn]] void fail(const std::string& key, const std::string& msg) const { fail_at(key, msg, get(key)); }
    [[noreturn]] void fail_here(const std::string& msg) const
    {
        const std::uint32_t ln = line();
        throw ScenarioError(*file_, path_, ln > 0 ? msg + " (line " + std::to_string(ln) + ")" : msg, ln);
    }

    const toml::node& require(const std::string& key) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) fail_at(key, "missing required key", nullptr);
        return *n;
    }

    // Numbers (integers accepted where a float is expected), finite and in range.
    double number(const std::string& key, const Range& r = kAny) const { return to_number(key, require(key), r); }
    std::optional<double> opt_number(const std::string& key, const Range& r = kAny) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) return std::nullopt;
        return to_number(key, *n, r);
    }
    double number_or(const std::string& key, double def, const Range& r = kAny) const
    {
        return opt_number(key, r).value_or(def);
    }

    std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) const
    {
        return to_integer(key, require(key), lo, hi);
    }
    std::optional<std::int64_t> opt_integer(const std::string& key, std::int64_t lo, std::int64_t hi) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) return std::nullopt;
        return to_integer(key, *n, lo, hi);
    }

    bool boolean(const std::string& key) const { return to_boolean(key, require(key)); }
    std::optional<bool> opt_boolean(const std::string& key) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) return std::nullopt;
        return to_boolean(key, *n);
    }

    std::string string(const std::string& key) const { return to_string(key, require(key)); }

    // An enum: the index of the string in `names`.
    int choice(const std::string& key, const std::vector<std::string>& names) const
    {
        return to_choice(key, require(key), names);
    }
    std::optional<int> opt_choice(const std::string& key, const std::vector<std::string>& names) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) return std::nullopt;
        return to_choice(key, *n, names);
    }

    Table table(const std::string& key, std::vector<std::string> known) const
    {
        return to_table(key, require(key), std::move(known));
    }
    std::optional<Table> opt_table(const std::string& key, std::vector<std::string> known) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) return std::nullopt;
        return to_table(key, *n, std::move(known));
    }

    const toml::array& array(const std::string& key) const { return to_array(key, require(key)); }
    const toml::array* opt_array(const std::string& key) const
    {
        const toml::node* n = get(key);
        return n == nullptr ? nullptr : &to_array(key, *n);
    }

    // A fixed-size array of numbers.
    std::vector<double> numbers(const std::string& key, std::size_t count, const Range& r = kAny) const
    {
        return to_numbers(key, require(key), count, r);
    }
    std::optional<std::vector<double>> opt_numbers(const std::string& key, std::size_t count,
                                                   const Range& r = kAny) const
    {
        const toml::node* n = get(key);
        if (n == nullptr) return std::nullopt;
        return to_numbers(key, *n, count, r);
    }

    // Element `i` of array `key` as a table with its own path "key[i]".
    Table element_table(const std::string& key, const toml::array& a, std::size_t i,
                        std::vector<std::string> known) const
    {
        const toml::node& n = a[i];
        const std::string sub = key + "[" + std::to_string(i) + "]";
        if (!n.is_table()) fail_at(sub, "must be a table, got " + type_name(n), &n);
        return Table(*file_, *n.as_table(), key_path(sub), std::move(known));
    }

private:
    double to_number(const std::string& key, const toml::node& n, const Range& r) const
    {
        double v;
        if (n.is_integer())
            v = static_cast<double>(*n.value_exact<std::int64_t>());
        else if (n.is_floating_point())
            v = *n.value_exact<double>();
        else
            fail_at(key, "must be a number, got " + type_name(n), &n);
        if (!std::isfinite(v)) fail_at(key, "must be a finite number, got " + num(v), &n);
        if (!r.contains(v)) fail_at(key, "must be " + r.describe() + ", got " + num(v), &n);
        return v;
    }
    std::int64_t to_integer(const std::string& key, const toml::node& n, std::int64_t lo, std::int64_t hi) const
    {
        if (!n.is_integer()) fail_at(key, "must be an integer, got " + type_name(n), &n);
        const std::int64_t v = *n.value_exact<std::int64_t>();
        if (v < lo || v > hi)
            fail_at(key,
                    "must be " +
                        (hi == std::numeric_limits<std::int64_t>::max()
                             ? ">= " + std::to_string(lo)
                             : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]") +
                        ", got " + std::to_string(v),
                    &n);
        return v;
    }
    bool to_boolean(const std::string& key, const toml::node& n) const
    {
        if (!n.is_boolean()) fail_at(key, "must be a boolean (true or false), got " + type_name(n), &n);
        return *n.value_exact<bool>();
    }
    std::string to_string(const std::string& key, const toml::node& n) const
    {
        if (!n.is_string()) fail_at(key, "must be a string, got " + type_name(n), &n);
        return *n.value_exact<std::string>();
    }
    int to_choice(const std::string& key, const toml::node& n, const std::vector<std::string>& names) const
    {
        if (!n.is_string()) fail_at(key, one_of(names) + ", got " + type_name(n), &n);
        const std::string s = *n.value_exact<std::string>();
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == s) return static_cast<int>(i);
        fail_at(key, one_of(names) + ", got " + quoted(s), &n);
    }
    Table to_table(const std::string& key, const toml::node& n, std::vector<std::string> known) const
    {
        if (!n.is_table()) fail_at(key, "must be a table, got " + type_name(n), &n);
        return Table(*file_, *n.as_table(), key_path(key), std::move(known));
    }
    const toml::array& to_array(const std::string& key, const toml::node& n) const
    {
        if (!n.is_array()) fail_at(key, "must be an array, got " + type_name(n), &n);
        return *n.as_array();
    }
    std::vector<double> to_numbers(const std::string& key, const toml::node& n, std::size_t count,
                                   const Range& r) const
    {
        const toml::array& a = to_array(key, n);
        if (a.size() != count)
            fail_at(key, "must be an array of " + std::to_string(count) + " numbers, got " +
                             std::to_string(a.size()) + " entries",
                    &n);
        std::vector<double> out;
        for (std::size_t i = 0; i < count; ++i)
            out.push_back(to_number(key + "[" + std::to_string(i) + "]", a[i], r));
        return out;
    }

    const std::string* file_;
    const toml::table* t_;
    std::string path_;
    std::vector<std::string> known_;
};

// ---------------------------------------------------------------------------------------
// Sections

const std::vector<std::string> kAirframeKeys = {"mass_kg", "gravity_mps2", "rho_kgpm3", "cd0", "cl0",
                                                "cl_alpha_per_deg", "wing_area_m2", "span_m", "chord_m"};

// [airframe] (all keys required) or a per-UAV override (each key optional, over `base`).
Airframe read_airframe(const Table& t, const Airframe* base)
{
    Airframe a = base != nullptr ? *base : Airframe{};
    auto get = [&](const char* key, double current, const Range& r) {
        return base != nullptr ? t.number_or(key, current, r) : t.number(key, r);
    };
    a.mass = get("mass_kg", a.mass, kPositive);
    a.g = get("gravity_mps2", a.g, kPositive);
    a.rho = get("rho_kgpm3", a.rho, kPositive);
    a.cd0 = get("cd0", a.cd0, kNonNegative);
    a.cl0 = get("cl0", a.cl0, kAny);
    // C_L^alpha is per degree in the file (Table 2, SPEC sec 1), per radian in memory.
    a.cl_alpha = base != nullptr && !t.has("cl_alpha_per_deg")
                     ? a.cl_alpha
                     : t.number("cl_alpha_per_deg", kPositive) / kDegToRad;
    a.wing_area = get("wing_area_m2", a.wing_area, kPositive);
    a.span = get("span_m", a.span, kPositive);
    a.chord = get("chord_m", a.chord, kPositive);
    return a;
}

struct Limits {
    double thrust_min_n, thrust_max_n, alpha_max_deg, phi_max_deg;
};

Limits read_limits(const Table& t)
{
    Limits l;
    l.thrust_min_n = t.number("thrust_min_n", kNonNegative);
    l.thrust_max_n = t.number("thrust_max_n");
    if (!(l.thrust_max_n > l.thrust_min_n))
        t.fail("thrust_max_n", "must be > thrust_min_n = " + num(l.thrust_min_n) + ", got " + num(l.thrust_max_n));
    l.alpha_max_deg = t.number("alpha_max_deg", open(0.0, 90.0));
    l.phi_max_deg = t.number("phi_max_deg", open(0.0, 90.0));
    return l;
}

InputLimits plant_limits_from(const Limits& l)
{
    InputLimits p;
    p.thrust_min = l.thrust_min_n;
    p.thrust_max = l.thrust_max_n;
    p.alpha_min = -deg(l.alpha_max_deg);
    p.alpha_max = deg(l.alpha_max_deg);
    p.phi_min = -deg(l.phi_max_deg);
    p.phi_max = deg(l.phi_max_deg);
    return p;
}

// [plant_limits]: each key optional, defaults from [limits] (symmetric alpha, phi).
InputLimits read_plant_limits(const Table& t, const Limits& l)
{
    InputLimits p;
    p.thrust_min = t.number_or("thrust_min_n", l.thrust_min_n);
    p.thrust_max = t.number_or("thrust_max_n", l.thrust_max_n);
    if (!(p.thrust_max > p.thrust_min))
        t.fail(t.has("thrust_max_n") ? "thrust_max_n" : "thrust_min_n",
               "thrust_max_n = " + num(p.thrust_max) + " must be > thrust_min_n = " + num(p.thrust_min));
    const double a_max = t.number_or("alpha_max_deg", l.alpha_max_deg, open(-90.0, 90.0));
    const double a_min = t.number_or("alpha_min_deg", -a_max, open(-90.0, 90.0));
    if (!(a_max > a_min))
        t.fail(t.has("alpha_min_deg") ? "alpha_min_deg" : "alpha_max_deg",
               "alpha_max_deg = " + num(a_max) + " must be > alpha_min_deg = " + num(a_min));
    const double f_max = t.number_or("phi_max_deg", l.phi_max_deg, open(-90.0, 90.0));
    const double f_min = t.number_or("phi_min_deg", -f_max, open(-90.0, 90.0));
    if (!(f_max > f_min))
        t.fail(t.has("phi_min_deg") ? "phi_min_deg" : "phi_max_deg",
               "phi_max_deg = " + num(f_max) + " must be > phi_min_deg = " + num(f_min));
    p.alpha_min = deg(a_min);
    p.alpha_max = deg(a_max);
    p.phi_min = deg(f_min);
    p.phi_max = deg(f_max);
    return p;
}

DivergenceLimits read_divergence(const Table& t)
{
    DivergenceLimits d;
    d.min_speed = t.number_or("min_speed_mps", d.min_speed, kNonNegative);
    d.min_airspeed = t.number_or("min_airspeed_mps", d.min_airspeed, kNonNegative);
    if (const auto v = t.opt_number("max_abs_path_angle_deg", open(0.0, 90.0))) d.max_abs_theta = deg(*v);
    d.max_abs_altitude = t.number_or("max_abs_altitude_m", d.max_abs_altitude, kPositive);
    return d;
}

const std::vector<std::string> kAxisKeys = {"offset_m", "rate_mps", "sin_amp_m", "cos_amp_m", "omega_radps",
                                            "phase_deg"};

TargetAxis read_axis(const Table& t)
{
    TargetAxis a;
    a.offset = t.number_or("offset_m", 0.0);
    a.rate = t.number_or("rate_mps", 0.0);
    a.sin_amp = t.number_or("sin_amp_m", 0.0);
    a.cos_amp = t.number_or("cos_amp_m", 0.0);
    a.omega = t.number_or("omega_radps", 0.0);
    a.phase = phase_rad(t.number_or("phase_deg", 0.0));
    return a;
}

WindConfig read_wind(const Table& t)
{
    WindConfig w;
    w.shear_enabled = t.boolean("shear");
    w.gust_enabled = t.boolean("gust");
    w.mean_speed = t.number("mean_speed_mps", kNonNegative);
    w.shear_log = t.number_or("shear_log", w.shear_log);
    w.shear_offset = t.number_or("shear_offset", w.shear_offset);
    w.min_altitude = t.number_or("min_altitude_m", w.min_altitude, kPositive);
    w.gust_std_ratio = t.number_or("gust_std_ratio", w.gust_std_ratio, kNonNegative);
    return w;
}

DisturbanceConfig read_disturbance(const Table& t)
{
    DisturbanceConfig d;
    d.enabled = t.boolean("enabled");
    // The shape is required when the disturbance is on; when it is off it may be given.
    if (d.enabled || t.has("amplitude_g")) {
        const std::vector<double> a = t.numbers("amplitude_g", 3);
        d.amplitude_x = a[0];
        d.amplitude_y = a[1];
        d.amplitude_z = a[2];
    }
    if (d.enabled || t.has("omega_radps")) d.omega = t.number("omega_radps");
    if (d.enabled || t.has("phase_step_deg")) d.phase_step = phase_rad(t.number("phase_step_deg"));
    return d;
}

// One fault channel of Table 3 (SPEC E12): {onset_s, eta_min, bias_n | bias_deg, rate_per_s}.
// With `base` every key is optional (a per-UAV override), without it every key is required.
FaultSchedule read_channel(const Table& t, bool thrust, const FaultSchedule* base)
{
    FaultSchedule f = base != nullptr ? *base : FaultSchedule{};
    auto get = [&](const char* key, double current, const Range& r) {
        return base != nullptr ? t.number_or(key, current, r) : t.number(key, r);
    };
    f.onset = get("onset_s", f.onset, kNonNegative);
    f.eta_min = get("eta_min", f.eta_min, closed(0.0, 1.0));
    if (thrust)
        f.bias = get("bias_n", f.bias, kAny);
    else if (base == nullptr || t.has("bias_deg"))
        f.bias = deg(t.number("bias_deg"));
    f.rate = get("rate_per_s", f.rate, kNonNegative);
    return f;
}

const std::vector<std::string> kThrustChannelKeys = {"onset_s", "eta_min", "bias_n", "rate_per_s"};
const std::vector<std::string> kAngleChannelKeys = {"onset_s", "eta_min", "bias_deg", "rate_per_s"};

// faults.actuator (3 channels: thrust, alpha, phi) or faults.sensor (2: theta, psi).
template <std::size_t N>
std::array<FaultSchedule, N> read_channels(const Table& t, const std::string& key, bool actuator,
                                           const std::array<FaultSchedule, N>* base)
{
    const toml::array& a = t.array(key);
    if (a.size() != N)
        t.fail(key, std::string("must be an array of ") + std::to_string(N) + " tables " +
                        (actuator ? "[thrust, alpha, phi]" : "[theta, psi]") + ", got " +
                        std::to_string(a.size()) + " entries");
    std::array<FaultSchedule, N> out{};
    for (std::size_t j = 0; j < N; ++j) {
        const bool thrust = actuator && j == 0;
        const Table c = t.element_table(key, a, j, thrust ? kThrustChannelKeys : kAngleChannelKeys);
        out[j] = read_channel(c, thrust, base != nullptr ? &(*base)[j] : nullptr);
    }
    return out;
}

struct FaultDefaults {
    bool enabled = false;
    std::optional<std::array<FaultSchedule, 3>> actuator;
    std::optional<std::array<FaultSchedule, 2>> sensor;
};

const std::vector<std::string> kFaultKeys = {"enabled", "actuator", "sensor"};

FaultDefaults read_fault_defaults(const Table& t)
{
    FaultDefaults d;
    d.enabled = t.boolean("enabled");
    if (d.enabled || t.has("actuator")) d.actuator = read_channels<3>(t, "actuator", true, nullptr);
    if (d.enabled || t.has("sensor")) d.sensor = read_channels<2>(t, "sensor", false, nullptr);
    return d;
}

// A UAV's faults: the [faults] defaults, overridden key by key by its own `faults` table.
void read_uav_faults(const Table& u, const FaultDefaults& def, UavConfig& cfg)
{
    bool enabled = def.enabled;
    std::optional<std::array<FaultSchedule, 3>> act = def.actuator;
    std::optional<std::array<FaultSchedule, 2>> sen = def.sensor;
    if (const auto t = u.opt_table("faults", kFaultKeys)) {
        enabled = t->opt_boolean("enabled").value_or(enabled);
        if (t->has("actuator")) act = read_channels<3>(*t, "actuator", true, act ? &*act : nullptr);
        if (t->has("sensor")) sen = read_channels<2>(*t, "sensor", false, sen ? &*sen : nullptr);
        if (enabled && !act)
            t->fail_at("actuator", "missing required key (faults are enabled and [faults] gives no actuator default)",
                       nullptr);
        if (enabled && !sen)
            t->fail_at("sensor", "missing required key (faults are enabled and [faults] gives no sensor default)",
                       nullptr);
    }
    cfg.actuator_faults = act.value_or(std::array<FaultSchedule, 3>{});
    cfg.sensor_faults = sen.value_or(std::array<FaultSchedule, 2>{});
    for (FaultSchedule& f : cfg.actuator_faults) f.enabled = enabled;
    for (FaultSchedule& f : cfg.sensor_faults) f.enabled = enabled;
}

// ---------------------------------------------------------------------------------------
// [controller]

struct ControllerBase {
    fc_controller_params p;  // everything but identity, role, topology, formation
    float m1, m2, m3, m4;    // DFTE gains: leaders m1, m2; followers m3, m4
};

float f32(double v) { return static_cast<float>(v); }

// The rows of fc_param_table.h as data: what the loader, status_key and the README's
// schema need of each.
struct ParamRow {
    const char* name;     // switching_l1_init
    const char* path;     // "switching.l1_init" (fc_status_field)
    char kind;            // 'F', 'I', 'U', 'E', 'B'
    bool from_file;       // load FILE: read at key by read_controller
    std::string key;      // "controller.switching.l1_init"
    std::vector<std::string> choices;  // E rows: the file's strings of 0, 1, ...
    Range range;          // FLT_MAX ends are unbounded
    fc_status status;     // FC_OK for B rows (never invalid)
    void* (*field)(fc_controller_params&);
    std::string value(const fc_controller_params& p) const;  // the field, in the file's terms

    std::string table() const { return key.substr(0, key.rfind('.')); }  // "controller.switching"
    std::string leaf() const { return key.substr(key.rfind('.') + 1); }   // "l1_init"
};

std::vector<std::string> split_words(const char* s)
{
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

Range row_range(double lo, double hi, bool lo_open, bool hi_open)
{
    const double inf = std::numeric_limits<double>::infinity();
    const double flt_max = static_cast<double>(FLT_MAX);
    return Range{lo <= -flt_max ? -inf : lo, hi >= flt_max ? inf : hi, !lo_open, !hi_open};
}

const std::vector<ParamRow>& param_rows()
{
#define FC_ERR_NONE FC_OK
#define PARAM_ROW(A, block, field_, name_, kind_, def, lit, lo, hi, range_, status_, load_, key_, \
                  choices_)                                                                      \
    ParamRow{#name_,                                                                             \
             FC_PARAM_PATH(block, field_),                                                       \
             #kind_[0],                                                                          \
             std::string(#load_) == "FILE",                                                      \
             key_,                                                                               \
             split_words(choices_),                                                              \
             row_range(static_cast<double>(lo), static_cast<double>(hi),                         \
                       FC_PARAM_LO_OPEN_##range_ != 0, FC_PARAM_HI_OPEN_##range_ != 0),          \
             FC_ERR_##status_,                                                                   \
             [](fc_controller_params& p) -> void* { return &FC_PARAM_REF(&p, block, field_); }},
    static const std::vector<ParamRow> rows = {FC_PARAM_TABLE(PARAM_ROW, 0)};
#undef PARAM_ROW
#undef FC_ERR_NONE
    return rows;
}

std::string ParamRow::value(const fc_controller_params& p) const
{
    void* f = field(const_cast<fc_controller_params&>(p));
    switch (kind) {
    case 'F': return num(*static_cast<float*>(f));
    case 'I': return std::to_string(*static_cast<int*>(f));
    case 'U': return std::to_string(*static_cast<std::uint32_t*>(f));
    case 'E': {
        const int v = *static_cast<int*>(f);  // every fc_* enum is int-sized
        return v >= 0 && static_cast<std::size_t>(v) < choices.size() ? quoted(choices[v]) : std::to_string(v);
    }
    default: return *static_cast<bool*>(f) ? "true" : "false";
    }
}

// The keys of one [controller.x] table: its rows' leaves (FILE and SET), then extra.
std::vector<std::string> table_keys(const std::string& table, std::initializer_list<const char*> extra = {})
{
    std::vector<std::string> keys;
    for (const ParamRow& r : param_rows())
        if (r.table() == table && std::find(keys.begin(), keys.end(), r.leaf()) == keys.end())
            keys.push_back(r.leaf());
    for (const char* e : extra) keys.emplace_back(e);
    return keys;
}

// Reads every FILE row of [controller.x] from t into p: floats in single precision
// within the row's range, integers within theirs, enums by name.
void read_param_rows(const Table& t, const std::string& table, fc_controller_params& p)
{
    for (const ParamRow& r : param_rows()) {
        if (!r.from_file || r.table() != table) continue;
        const std::string k = r.leaf();
        void* f = r.field(p);
        switch (r.kind) {
        case 'F':
            if (const auto v = t.opt_number(k)) {
                const float x = f32(*v);
                if (!std::isfinite(x) || !r.range.contains(static_cast<double>(x)))
                    t.fail(k, "must be " + r.range.describe() + ", got " + num(*v));
                *static_cast<float*>(f) = x;
            }
            break;
        case 'I':
            if (const auto v = t.opt_integer(k, static_cast<std::int64_t>(r.range.lo),
                                             static_cast<std::int64_t>(r.range.hi)))
                *static_cast<int*>(f) = static_cast<int>(*v);
            break;
        case 'U':
            if (const auto v = t.opt_integer(k, static_cast<std::int64_t>(r.range.lo),
                                             static_cast<std::int64_t>(r.range.hi)))
                *static_cast<std::uint32_t*>(f) = static_cast<std::uint32_t>(*v);
            break;
        case 'E':
            if (const auto v = t.opt_choice(k, r.choices)) *static_cast<int*>(f) = *v;
            break;
        default:
            if (const auto v = t.opt_boolean(k)) *static_cast<bool*>(f) = *v;
            break;
        }
    }
}

void set_f(const Table& t, const char* key, float& field)
{
    if (const auto v = t.opt_number(key)) field = f32(*v);
}

ControllerBase read_controller(const Table& c, const Airframe& af, double cl_alpha_per_deg, const Limits& lim,
                               double dt_s, ControllerPreset& preset)
{
    ControllerBase b;
    preset = static_cast<ControllerPreset>(c.choice("preset", {"default", "literal"}));
    if (preset == ControllerPreset::Default)
        fc_controller_default_params(&b.p);
    else
        fc_controller_literal_params(&b.p);
    fc_controller_params& p = b.p;
    p.dt = f32(dt_s);

    // The controller's model of the airframe is the nominal [airframe] (per-UAV airframe
    // overrides perturb only the plant: Monte Carlo of sec 4.4), its limits [limits].
    // Conversions in single precision, as the firmware's own defaults are written.
    p.alloc.mass = f32(af.mass);
    p.alloc.gravity = f32(af.g);
    p.alloc.rho = f32(af.rho);
    p.alloc.wing_area = f32(af.wing_area);
    p.alloc.cl0 = f32(af.cl0);
    p.alloc.cl_alpha = f32(cl_alpha_per_deg) / FC_DEG2RAD;  // per degree in the file
    p.alloc.cd0 = f32(af.cd0);
    p.alloc.chord = f32(af.chord);
    p.alloc.span = f32(af.span);
    p.alloc.thrust_min = f32(lim.thrust_min_n);
    p.alloc.thrust_max = f32(lim.thrust_max_n);
    p.alloc.alpha_max = f32(lim.alpha_max_deg) * FC_DEG2RAD;
    p.alloc.phi_max = f32(lim.phi_max_deg) * FC_DEG2RAD;

    // Every [controller.x] table: the FILE rows of fc_param_table.h, then the keys the
    // table sets by rule (dfte m1..m4, the STA/FSTA gain arrays).
    std::map<std::string, Table> sub;
    for (const char* name : {"dfte", "fteso", "nitsm", "switching", "alloc", "comms", "fault_estimation"}) {
        const std::string table = std::string("controller.") + name;
        const std::vector<std::string> keys =
            std::string(name) == "dfte" ? table_keys(table, {"m3", "m4"}) : table_keys(table);
        if (auto t = c.opt_table(name, keys)) {
            read_param_rows(*t, table, p);
            sub.emplace(name, std::move(*t));
        }
    }
    auto given = [&](const char* table, const char* key) {
        const auto it = sub.find(table);
        return it != sub.end() && it->second.has(key);
    };

    b.m1 = p.dfte.kp;
    b.m2 = p.dfte.kv;
    if (const auto it = sub.find("dfte"); it != sub.end()) {
        set_f(it->second, "m1", b.m1);
        set_f(it->second, "m2", b.m2);
    }
    b.m3 = b.m1;  // SPEC E6: m3 = m1, m4 = m2 unless given
    b.m4 = b.m2;
    if (const auto it = sub.find("dfte"); it != sub.end()) {
        set_f(it->second, "m3", b.m3);
        set_f(it->second, "m4", b.m4);
    }
    // beta2 = 2 beta1 / (beta1 + 1) and sigma2 = 2 sigma1 - 1 (27) follow unless given.
    if (given("nitsm", "beta1") && !given("nitsm", "beta2"))
        p.nitsm.beta2 = 2.0f * p.nitsm.beta1 / (p.nitsm.beta1 + 1.0f);
    if (given("switching", "sigma1") && !given("switching", "sigma2"))
        p.switching.sigma2 = 2.0f * p.switching.sigma1 - 1.0f;
    const Table* sw = sub.count("switching") ? &sub.at("switching") : nullptr;
    if (sw) {
        fc_switching_params& s = p.switching;
        if (sw->has("sta_gains") && sw->has("fsta_gains"))
            sw->fail("fsta_gains", "give sta_gains (STA: k1, k2) or fsta_gains (FSTA: k1..k4), not both");
        if (const auto g = sw->opt_numbers("sta_gains", 2))
            for (std::size_t j = 0; j < 2; ++j) s.sta_k[j] = f32((*g)[j]);
        if (const auto g = sw->opt_numbers("fsta_gains", 4))
            for (std::size_t j = 0; j < 4; ++j) s.sta_k[j] = f32((*g)[j]);
    }
    // The discrete-time bound of SPEC E21 (which fc_controller_init enforces too), checked
    // here to say it in the file's terms.
    const fc_switching_params& s = p.switching;
    if (s.law == FC_SW_AESTW && s.adaptation == FC_ADAPT_DEADZONE_LEAK) {
        const char* key = "l1_max";
        if (sw && !sw->has("l1_max")) key = sw->has("delta_s") ? "delta_s" : sw->has("sigma1") ? "sigma1" : key;
        auto refuse = [&](const std::string& msg) {
            if (sw) sw->fail(key, msg);
            c.fail_at("switching." + std::string(key), msg, nullptr);
        };
        const float bound = fc_switching_l1_bound(s.delta_s, s.sigma1, p.dt);
        if (std::isfinite(s.l1_max) && std::isfinite(bound) && s.l1_max > bound) {
            char b[32];
            std::snprintf(b, sizeof b, "%.2f", static_cast<double>(bound));
            refuse(num(s.l1_max) + " exceeds the E21 bound " + b + " for dt = " + num(dt_s) +
                   " s (l1_max <= 0.6 * 2 delta_s^(1 - sigma1) / dt, delta_s = " +
                   num(s.delta_s) + ", sigma1 = " + num(s.sigma1) + ")");
        }
        if (std::isfinite(s.l1_max) && s.l1_max < s.l1_init)
            refuse("l1_max = " + num(s.l1_max) + " must be >= l1_init = " +
                   num(s.l1_init));
    }
    return b;
}

std::string kind_name(const ParamRow& r)
{
    switch (r.kind) {
    case 'F': return "float";
    case 'I': return "int";
    case 'U': return "int";
    case 'E': return "string";
    default: return "bool";
    }
}

std::string values_of(const ParamRow& r)
{
    if (r.kind == 'B') return "";
    if (r.kind == 'E') {
        std::string v;
        for (std::size_t i = 0; i < r.choices.size(); ++i) v += (i ? ", " : "") + quoted(r.choices[i]);
        return v;
    }
    return r.range.describe();
}

// The TOML key an fc_controller_init status blames (fc_status_field in the file's terms):
// the key of its fc_param_table.h row, or a topology key.
std::string status_key(fc_status st, std::size_t uav, bool leader, fc_switching_law law)
{
    const std::string u = "uav[" + std::to_string(uav) + "]";
    switch (st) {
    case FC_ERR_ROLE: return u + ".role";
    case FC_ERR_TARGET_ACCESS:
    case FC_ERR_N_NEIGHBOURS:
    case FC_ERR_NEIGHBOUR_ID:
    case FC_ERR_NEIGHBOUR_WEIGHT:
    case FC_ERR_TARGET_WEIGHT: return "topology.edges";
    case FC_ERR_INITIAL_STATE: return u + ".position_m";
    case FC_ERR_DFTE_KP: return leader ? "controller.dfte.m1" : "controller.dfte.m3";
    case FC_ERR_DFTE_KV: return leader ? "controller.dfte.m2" : "controller.dfte.m4";
    default: break;
    }
    for (const ParamRow& r : param_rows()) {
        if (r.kind == 'B' || r.status != st) continue;
        std::string key = r.key;
        if (key.rfind("uav[i]", 0) == 0) key = u + key.substr(6);
        if (law == FC_SW_FSTA && r.table() == "controller.switching" && r.leaf() == "sta_gains")
            key = "controller.switching.fsta_gains";  // FSTA sets k1, k2 from fsta_gains too
        return key;
    }
    return "controller";
}

// ---------------------------------------------------------------------------------------
// [[uav]] and [topology]

struct UavEntry {
    Table table;
    int id;
    bool leader;
};

const std::vector<std::string> kUavKeys = {"id",          "role",        "position_m", "speed_mps", "path_angle_deg",
                                           "heading_deg", "formation",   "airframe",   "faults"};

// The topology checks of eq (14), Assumption 2 and Assumption 3 (SPEC sec 3).
void check_topology(const Table& topo, const std::vector<Edge>& edges, const std::vector<UavEntry>& uavs,
                    const std::map<int, std::size_t>& index)
{
    const std::size_t n = uavs.size();
    auto is_leader = [&](int id) { return uavs[index.at(id)].leader; };
    // hears[i]: the ids UAV i hears (0 = target), with their weights.
    std::vector<std::map<int, double>> hears(n);
    for (const Edge& e : edges) hears[index.at(e.receiver)][e.sender] = e.weight;

    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t count = hears[i].size() - hears[i].count(0);
        if (count > static_cast<std::size_t>(FC_MAX_NEIGHBOURS))
            topo.fail("edges", "UAV " + std::to_string(uavs[i].id) + " hears " + std::to_string(count) +
                                   " neighbours, more than FC_MAX_NEIGHBOURS = " + std::to_string(FC_MAX_NEIGHBOURS));
    }
    // Assumption 3 (second half): leader-leader and follower-follower edges go both ways, with
    // one weight (the leaders' and the followers' graphs are undirected).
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
    // Reachability: information flows sender -> receiver.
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
    // Assumption 2: every leader is reachable from the target through target->leader and
    // leader->leader edges.
    const std::set<int> from_target = reach({0}, true);
    for (const UavEntry& u : uavs)
        if (u.leader && !from_target.count(u.id))
            topo.fail_here("Assumption 2 violated: leader " + std::to_string(u.id) +
                           " is not reachable from the target (no path target -> leaders -> " +
                           std::to_string(u.id) + ")");
    // Assumption 3: every follower is reachable from some leader.
    std::set<int> leaders;
    for (const UavEntry& u : uavs)
        if (u.leader) leaders.insert(u.id);
    const std::set<int> from_leaders = reach(leaders, false);
    for (const UavEntry& u : uavs)
        if (!u.leader && !from_leaders.count(u.id))
            topo.fail_here("Assumption 3 violated: follower " + std::to_string(u.id) +
                           " is not reachable from any leader");
}

std::vector<Edge> read_edges(const Table& topo, const std::map<int, std::size_t>& index,
                             const std::vector<UavEntry>& uavs)
{
    const toml::array& a = topo.array("edges");
    std::vector<Edge> edges;
    std::set<std::pair<int, int>> seen;
    for (std::size_t k = 0; k < a.size(); ++k) {
        const std::string key = "edges[" + std::to_string(k) + "]";
        const toml::node& n = a[k];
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
        edges.push_back(edge);
    }
    return edges;
}

// ---------------------------------------------------------------------------------------
// The whole file

const std::vector<std::string> kTopKeys = {"run",    "bus",    "airframe",    "limits", "plant_limits",
                                           "divergence", "controller", "target", "wind", "disturbance",
                                           "faults", "uav",    "topology", "network"};

// [network] (sitl/scenario/README.md, "[network]"): read after the UAVs, the topology and
// the controllers, which its rules refer to.
NetworkSettings read_network(const Table& net, const Scenario& sc, const std::map<int, std::size_t>& index)
{
    NetworkSettings n;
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
    auto known_uav = [&](const Table& t, const std::string& key) {
        const int id = static_cast<int>(t.integer(key, 1, 65535));
        if (!index.count(id)) t.fail(key, std::to_string(id) + " is not the id of any [[uav]]");
        return id;
    };
    if (const toml::array* a = net.opt_array("outage")) {
        if (a->size() > kMaxNetworkEvents)
            net.fail("outage", "at most " + std::to_string(kMaxNetworkEvents) + " outages, got " + std::to_string(a->size()));
        for (std::size_t i = 0; i < a->size(); ++i) {
            const Table t = net.element_table("outage", *a, i, {"uav", "peer", "from_s", "to_s"});
            NetworkOutage o;
            o.uav = known_uav(t, "uav");
            if (t.has("peer")) {
                o.peer = known_uav(t, "peer");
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
    if (const toml::array* a = net.opt_array("crash")) {
        if (a->size() > kMaxNetworkEvents)
            net.fail("crash", "at most " + std::to_string(kMaxNetworkEvents) + " crashes, got " + std::to_string(a->size()));
        for (std::size_t i = 0; i < a->size(); ++i) {
            const Table t = net.element_table("crash", *a, i, {"uav", "at_s", "restart_s"});
            NetworkCrash c;
            c.uav = known_uav(t, "uav");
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
    return n;
}

bool valid_name(const std::string& s)
{
    if (s.empty()) return false;
    for (char ch : s) {
        const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                        ch == '_' || ch == '-' || ch == '.';
        if (!ok) return false;
    }
    return true;
}

Scenario build(const toml::table& root_table, const std::string& file)
{
    Scenario sc;
    const Table root(file, root_table, "", kTopKeys);

    // [run]
    const Table run = root.table("run", {"name", "duration_s", "dt_s", "substeps", "seed"});
    sc.name = run.string("name");
    if (!valid_name(sc.name))
        run.fail("name", "must be a non-empty name of letters, digits, '_', '-', '.', got " + quoted(sc.name));
    sc.duration_s = run.number("duration_s", kPositive);
    sc.dt_s = run.number("dt_s", half_open(0.0, 1.0));
    const double steps = sc.duration_s / sc.dt_s;
    sc.n_steps = static_cast<std::int64_t>(std::llround(steps));
    if (sc.n_steps < 1 || std::fabs(steps - static_cast<double>(sc.n_steps)) > 1e-6)
        run.fail("duration_s", "must be a whole number (>= 1) of steps dt_s = " + num(sc.dt_s) + ", got " +
                                   num(sc.duration_s) + " s = " + num(steps) + " steps");
    const int substeps = static_cast<int>(run.opt_integer("substeps", 1, 1000).value_or(1));
    sc.seed = static_cast<std::uint64_t>(run.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));

    // [bus]
    if (const auto bus = root.opt_table("bus", {"timeout_s", "on_timeout"})) {
        sc.bus.timeout_s = bus->number_or("timeout_s", sc.bus.timeout_s, kPositive);
        if (const auto v = bus->opt_choice("on_timeout", {"stop", "hold"})) sc.bus.on_timeout = static_cast<OnTimeout>(*v);
    }

    // [airframe], [limits], [plant_limits], [divergence]
    const Table airframe_table = root.table("airframe", kAirframeKeys);
    const Airframe airframe = read_airframe(airframe_table, nullptr);
    const Limits limits = read_limits(root.table("limits", {"thrust_min_n", "thrust_max_n", "alpha_max_deg", "phi_max_deg"}));
    InputLimits plimits = plant_limits_from(limits);
    if (const auto t = root.opt_table("plant_limits", {"thrust_min_n", "thrust_max_n", "alpha_min_deg", "alpha_max_deg",
                                                       "phi_min_deg", "phi_max_deg"}))
        plimits = read_plant_limits(*t, limits);
    if (const auto t = root.opt_table("divergence", {"min_speed_mps", "min_airspeed_mps", "max_abs_path_angle_deg",
                                                     "max_abs_altitude_m"}))
        sc.plant.divergence = read_divergence(*t);

    // [controller]
    const ControllerBase cbase =
        read_controller(root.table("controller", {"preset", "dfte", "fteso", "nitsm", "switching", "alloc", "comms", "fault_estimation"}),
                        airframe, airframe_table.number("cl_alpha_per_deg"), limits, sc.dt_s, sc.preset);

    // [target], [wind], [disturbance], [faults]
    const Table target = root.table("target", {"x", "y", "z"});
    static const char* const axis_name[3] = {"x", "y", "z"};
    for (std::size_t j = 0; j < 3; ++j) sc.plant.target.axis[j] = read_axis(target.table(axis_name[j], kAxisKeys));
    sc.plant.wind = read_wind(root.table("wind", {"shear", "gust", "mean_speed_mps", "shear_log", "shear_offset",
                                                  "min_altitude_m", "gust_std_ratio"}));
    sc.plant.disturbance =
        read_disturbance(root.table("disturbance", {"enabled", "amplitude_g", "omega_radps", "phase_step_deg"}));
    const FaultDefaults faults = read_fault_defaults(root.table("faults", kFaultKeys));

    // [[uav]]
    const toml::array& ua = root.array("uav");
    if (ua.empty()) root.fail("uav", "must list at least one UAV");
    std::vector<UavEntry> uavs;
    std::map<int, std::size_t> index;
    for (std::size_t i = 0; i < ua.size(); ++i) {
        const Table u = root.element_table("uav", ua, i, kUavKeys);
        const int id = static_cast<int>(u.integer("id", 1, 65535));
        const auto dup = index.find(id);
        if (dup != index.end())
            u.fail("id", std::to_string(id) + " duplicates the id of uav[" + std::to_string(dup->second) + "]");
        const bool leader = u.choice("role", {"leader", "follower"}) == 0;
        index[id] = i;
        uavs.push_back(UavEntry{u, id, leader});

        UavConfig c;
        c.id = id;
        c.is_leader = leader;
        c.airframe = airframe;
        if (const auto t = u.opt_table("airframe", kAirframeKeys)) c.airframe = read_airframe(*t, &airframe);
        c.limits = plimits;
        const std::vector<double> pos = u.numbers("position_m", 3);
        c.initial.p = Eigen::Vector3d(pos[0], pos[1], pos[2]);
        c.initial.V = u.number("speed_mps", kPositive);
        c.initial.theta = deg(u.number("path_angle_deg", open(-90.0, 90.0)));
        c.initial.psi = deg(u.number("heading_deg"));
        read_uav_faults(u, faults, c);
        if (leader) {
            const Table f = u.table("formation", {"radius_m", "rate_radps", "phase_deg", "height_m"});
            c.formation.radius = f.number("radius_m", kNonNegative);
            c.formation.omega = f.number("rate_radps");
            c.formation.phase = phase_rad(f.number("phase_deg"));
            c.formation.height = f.number("height_m");
        } else if (u.has("formation")) {
            u.fail("formation", "a follower has no formation offset (h = 0, eq (22)): remove this key");
        }
        sc.plant.uavs.push_back(c);
    }

    // [topology]
    const Table topo = root.table("topology", {"edges"});
    sc.edges = read_edges(topo, index, uavs);
    check_topology(topo, sc.edges, uavs, index);

    // Plant settings
    sc.plant.dt = sc.dt_s;
    sc.plant.substeps = substeps;
    sc.plant.seed = sc.seed;

    // One controller per UAV, validated by the firmware itself.
    for (std::size_t i = 0; i < uavs.size(); ++i) {
        const UavConfig& u = sc.plant.uavs[i];
        fc_controller_params p = cbase.p;
        p.id = static_cast<std::uint16_t>(u.id);
        p.role = u.is_leader ? FC_ROLE_LEADER : FC_ROLE_FOLLOWER;
        p.hears_target = false;
        p.n_neighbours = 0;
        for (const Edge& e : sc.edges) {
            if (e.receiver != u.id) continue;
            if (e.sender == 0) {
                p.hears_target = true;
                p.target_weight = f32(e.weight);
            } else {
                p.neighbour_ids[p.n_neighbours] = static_cast<std::uint16_t>(e.sender);
                p.neighbour_weights[p.n_neighbours] = f32(e.weight);
                ++p.n_neighbours;
            }
        }
        p.formation.radius = f32(u.formation.radius);
        p.formation.rate = f32(u.formation.omega);
        p.formation.phase = f32(u.formation.phase);
        p.formation.height = f32(u.formation.height);
        p.dfte.kp = u.is_leader ? cbase.m1 : cbase.m3;
        p.dfte.kv = u.is_leader ? cbase.m2 : cbase.m4;
        p.dfte.use_offsets = u.is_leader;

        fc_vec3 p0, q0;
        controller_initial_state(u, p0, q0);
        fc_controller c;
        const fc_status st = fc_controller_init(&c, &p, p0, q0);
        if (st != FC_OK)
            throw ScenarioError(file, status_key(st, i, u.is_leader, p.switching.law),
                                std::string(fc_status_name(st)) + " (fc_controller_init refused uav " +
                                    std::to_string(u.id) + ": " + fc_status_field(st) + ")");
        sc.controllers.push_back(p);
    }

    if (const auto t = root.opt_table("network", {"seed", "loss_prob", "burst_len_s", "delay_s", "jitter_s", "outage",
                                                  "crash"}))
        sc.network = read_network(*t, sc, index);

    // The plant's own checks, once, before anything starts.
    try {
        const Plant plant(sc.plant);
        (void)plant;
    } catch (const std::exception& e) {
        throw ScenarioError(file, "plant", std::string("the plant refuses the configuration: ") + e.what());
    }
    return sc;
}

Scenario parse_named(const std::string& text, const std::string& file, const LoadOptions& opt)
{
    limits::check_text(text, file, opt);  // before toml++ recurses into it
    toml::table root;
    try {
        root = toml::parse(text, file);
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw ScenarioError(file, "", "TOML syntax error: " + std::string(e.description()), b.line, b.column);
    }
    limits::check_table(root, file, opt);
    Scenario sc = build(root, file);
    limits::check_built(sc, file);
    sc.toml_text = text;
    return sc;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& name_for_errors, const LoadOptions& opt)
{
    return parse_named(text, name_for_errors, opt);
}

Scenario load_scenario(const std::string& path, const LoadOptions& opt)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ScenarioError(path, "", "cannot open the file");
    // at most the size limit + 1 byte is read: a huge file (or /dev/zero) is refused by
    // check_text without being held in memory
    std::string text;
    const std::uintmax_t limit = limits::read_limit(opt);
    char buf[65536];
    while (in && text.size() < limit) {
        in.read(buf, static_cast<std::streamsize>(std::min<std::uintmax_t>(sizeof buf, limit - text.size())));
        text.append(buf, static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) throw ScenarioError(path, "", "cannot read the file");
    Scenario sc = parse_named(text, path, opt);
    sc.path = path;
    return sc;
}

// {"key": value, ...} of every FILE row at a preset (`fcswarm-scenario preset NAME`).
std::string controller_preset_json(ControllerPreset preset)
{
    fc_controller_params p;
    if (preset == ControllerPreset::Default)
        fc_controller_default_params(&p);
    else
        fc_controller_literal_params(&p);
    std::string out = "{";
    for (const ParamRow& r : param_rows()) {
        if (!r.from_file) continue;
        out += (out.size() > 1 ? ", " : "") + quoted(r.key) + ": " + r.value(p);
    }
    return out + "}";
}

// The README's schema of the parameters (sitl/scenario/README.md, `fcswarm-scenario schema`).
std::string controller_schema_markdown()
{
    fc_controller_params def, lit;
    fc_controller_default_params(&def);
    fc_controller_literal_params(&lit);
    std::ostringstream out;
    out << "Every key of the `[controller.*]` tables that sets one parameter (optional; the preset's\n"
           "value when absent; floats are converted to single precision and must lie in the range):\n\n"
           "| key | type | range / values | `default` | `literal` | maps to |\n"
           "|---|---|---|---|---|---|\n";
    for (const ParamRow& r : param_rows()) {
        if (!r.from_file) continue;
        const std::string table = r.table().substr(std::string("controller.").size());
        out << "| `[controller." << table << "]` `" << r.leaf() << "` | " << kind_name(r) << " | "
            << values_of(r) << " | " << r.value(def) << " | " << r.value(lit) << " | `" << r.path << "` |\n";
    }
    out << "\nThe other parameters, set by the loader from the key shown (unit conversions in the\n"
           "text below; the firmware's own default when the controller is built without a file):\n\n"
           "| parameter | from | range | firmware default |\n"
           "|---|---|---|---|\n";
    for (const ParamRow& r : param_rows()) {
        if (r.from_file) continue;
        out << "| `" << r.path << "` | `" << r.key << "` | " << values_of(r) << " | " << r.value(def) << " |\n";
    }
    return out.str();
}

}  // namespace fcswarm
