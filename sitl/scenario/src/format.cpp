// Error-message formatting: ScenarioError's what() and the values a message shows.
#include "format.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

#include "fcswarm/scenario.hpp"

namespace fcswarm {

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

namespace reader {

namespace {

template <typename T>
std::string shortest(T v)
{
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace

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

}  // namespace reader

}  // namespace fcswarm
