// The parameter mapping of fc_param_table.h (params.hpp), and the public schema and
// preset printers of fcswarm/scenario.hpp built on it.
#include "params.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "fcswarm/scenario.hpp"

namespace fcswarm {

namespace reader {

namespace {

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

}  // namespace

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

std::vector<std::string> table_keys(const std::string& table, std::initializer_list<const char*> extra)
{
    std::vector<std::string> keys;
    for (const ParamRow& r : param_rows())
        if (r.table() == table && std::find(keys.begin(), keys.end(), r.leaf()) == keys.end())
            keys.push_back(r.leaf());
    for (const char* e : extra) keys.emplace_back(e);
    return keys;
}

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

}  // namespace reader

using reader::param_rows;
using reader::ParamRow;
using reader::quoted;

namespace {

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

}  // namespace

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
