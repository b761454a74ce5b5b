// The TOML readers and value checks: Table's constructor, its failures and conversions.
#include "table.hpp"

#include <algorithm>
#include <utility>

#include "fcswarm/scenario.hpp"

namespace fcswarm::reader {

Table::Table(const std::string& file, const toml::table& t, std::string path, std::vector<std::string> known)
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

void Table::fail_at(const std::string& key, const std::string& msg, const toml::node* n) const
{
    const std::uint32_t ln = n != nullptr ? n->source().begin.line : line();
    throw ScenarioError(*file_, key_path(key), ln > 0 ? msg + " (line " + std::to_string(ln) + ")" : msg, ln);
}

void Table::fail_here(const std::string& msg) const
{
    const std::uint32_t ln = line();
    throw ScenarioError(*file_, path_, ln > 0 ? msg + " (line " + std::to_string(ln) + ")" : msg, ln);
}

const toml::node& Table::require(const std::string& key) const
{
    const toml::node* n = get(key);
    if (n == nullptr) fail_at(key, "missing required key", nullptr);
    return *n;
}

Table Table::element_table(const std::string& key, const toml::array& a, std::size_t i,
                           std::vector<std::string> known) const
{
    const toml::node& n = a[i];
    const std::string sub = key + "[" + std::to_string(i) + "]";
    if (!n.is_table()) fail_at(sub, "must be a table, got " + type_name(n), &n);
    return Table(*file_, *n.as_table(), key_path(sub), std::move(known));
}

double Table::to_number(const std::string& key, const toml::node& n, const Range& r) const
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

std::int64_t Table::to_integer(const std::string& key, const toml::node& n, std::int64_t lo, std::int64_t hi) const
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

bool Table::to_boolean(const std::string& key, const toml::node& n) const
{
    if (!n.is_boolean()) fail_at(key, "must be a boolean (true or false), got " + type_name(n), &n);
    return *n.value_exact<bool>();
}

std::string Table::to_string(const std::string& key, const toml::node& n) const
{
    if (!n.is_string()) fail_at(key, "must be a string, got " + type_name(n), &n);
    return *n.value_exact<std::string>();
}

int Table::to_choice(const std::string& key, const toml::node& n, const std::vector<std::string>& names) const
{
    if (!n.is_string()) fail_at(key, one_of(names) + ", got " + type_name(n), &n);
    const std::string s = *n.value_exact<std::string>();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == s) return static_cast<int>(i);
    fail_at(key, one_of(names) + ", got " + quoted(s), &n);
}

Table Table::to_table(const std::string& key, const toml::node& n, std::vector<std::string> known) const
{
    if (!n.is_table()) fail_at(key, "must be a table, got " + type_name(n), &n);
    return Table(*file_, *n.as_table(), key_path(key), std::move(known));
}

const toml::array& Table::to_array(const std::string& key, const toml::node& n) const
{
    if (!n.is_array()) fail_at(key, "must be an array, got " + type_name(n), &n);
    return *n.as_array();
}

std::vector<double> Table::to_numbers(const std::string& key, const toml::node& n, std::size_t count,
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

}  // namespace fcswarm::reader
