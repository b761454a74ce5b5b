// Error-message formatting of the scenario loader: values as the file would write them.
// Internal to sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_FORMAT_HPP
#define FCSWARM_SCENARIO_FORMAT_HPP

#include <string>
#include <vector>

#include <toml++/toml.h>

namespace fcswarm::reader {

// Shortest decimal that reads back as v (as a double, or as a float for the
// single-precision controller parameters).
std::string num(double v);
std::string num(float v);

std::string quoted(const std::string& s);

// "a table", "an integer", ... of a TOML node (what a message says was found).
std::string type_name(const toml::node& n);

// `must be "a" or "b"` / `must be "a", "b" or "c"`
std::string one_of(const std::vector<std::string>& names);

// "a, b, c"
std::string join(const std::vector<std::string>& v);

// float of a file's double (the controller's parameters are single precision)
inline float f32(double v) { return static_cast<float>(v); }

}  // namespace fcswarm::reader

#endif
