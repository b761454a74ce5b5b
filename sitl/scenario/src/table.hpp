// The TOML readers and value checks of the scenario loader: a table of the file being
// read, whose unknown keys are refused on construction and whose typed getters refuse a
// value of the wrong type or out of its Range, with a ScenarioError "file:key: ...".
// Internal to sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_TABLE_HPP
#define FCSWARM_SCENARIO_TABLE_HPP

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "format.hpp"

namespace fcswarm::reader {

// A range of values: [lo, hi], either end open or infinite.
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
inline Range open(double lo, double hi) { return Range{lo, hi, false, false}; }
inline Range closed(double lo, double hi) { return Range{lo, hi, true, true}; }
inline Range half_open(double lo, double hi) { return Range{lo, hi, false, true}; }  // (lo, hi]

// A table of the file being read: known keys checked on construction, typed getters.
class Table {
public:
    Table(const std::string& file, const toml::table& t, std::string path, std::vector<std::string> known);

    const std::string& path() const { return path_; }
    const std::string& file() const { return *file_; }
    std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    std::uint32_t line() const { return t_->source().begin.line; }
    const toml::node* get(const std::string& key) const { return t_->get(key); }
    bool has(const std::string& key) const { return get(key) != nullptr; }

    // A ScenarioError at key (the line of node n, else of the table).
    [[noreturn]] void fail_at(const std::string& key, const std::string& msg, const toml::node* n) const;
    [[noreturn]] void fail(const std::string& key, const std::string& msg) const { fail_at(key, msg, get(key)); }
    // A ScenarioError at the table itself.
    [[noreturn]] void fail_here(const std::string& msg) const;

    const toml::node& require(const std::string& key) const;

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
                        std::vector<std::string> known) const;

private:
    double to_number(const std::string& key, const toml::node& n, const Range& r) const;
    std::int64_t to_integer(const std::string& key, const toml::node& n, std::int64_t lo, std::int64_t hi) const;
    bool to_boolean(const std::string& key, const toml::node& n) const;
    std::string to_string(const std::string& key, const toml::node& n) const;
    int to_choice(const std::string& key, const toml::node& n, const std::vector<std::string>& names) const;
    Table to_table(const std::string& key, const toml::node& n, std::vector<std::string> known) const;
    const toml::array& to_array(const std::string& key, const toml::node& n) const;
    std::vector<double> to_numbers(const std::string& key, const toml::node& n, std::size_t count,
                                   const Range& r) const;

    const std::string* file_;
    const toml::table* t_;
    std::string path_;
    std::vector<std::string> known_;
};

}  // namespace fcswarm::reader

#endif
