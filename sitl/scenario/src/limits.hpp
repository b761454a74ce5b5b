// Input bounds of the scenario loader (limits.cpp): what a file may ask of the host
// before anything is parsed, built or started. Internal to sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_LIMITS_HPP
#define FCSWARM_SCENARIO_LIMITS_HPP

#include <cstdint>
#include <string>

#include <toml++/toml.h>

#include "fcswarm/scenario.hpp"

namespace fcswarm::limits {

// Before toml++ sees the text: size, longest line, nesting depth (dotted-key components
// plus [ ] / { } nesting: toml++ parses nesting recursively, a 50,000-component dotted
// key overflows its stack).
void check_text(const std::string& text, const std::string& file, const LoadOptions& opt);

// After parsing, before the scenario is built: the number of steps [run] asks for and
// the size of the log they imply, from the raw values (so that duration_s = 1e15 is
// refused for what it is, before any conversion of the step count).
void check_table(const toml::table& root, const std::string& file, const LoadOptions& opt);

// After building: every UAV id fits the bus layout (sitl/common/fc_bus.h), so that
// `check` and the batch refuse what a multi-process run would.
void check_built(const Scenario& sc, const std::string& file);

// Bytes of a file read before the rest is refused (the file-size limit + 1).
std::uintmax_t read_limit(const LoadOptions& opt);

}  // namespace fcswarm::limits

#endif
