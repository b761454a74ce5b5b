// Shared declarations of the scenario loader's Check suites (run from the top directory).
#ifndef FCSWARM_SCENARIO_TEST_HPP
#define FCSWARM_SCENARIO_TEST_HPP

#include <string>
#include <vector>

#include "fc_controller.h"
#include "fcswarm/plant.hpp"
#include "fcswarm/scenario.hpp"
#include "fcswarm/scenarios.hpp"

// Last, after every C++ header: check.h defines a function-like macro `fail` that breaks <ios>.
#include <check.h>
#undef fail

Suite* scenario_canonical_suite();
Suite* scenario_schema_suite();
Suite* scenario_errors_suite();
Suite* scenario_cli_suite();
Suite* scenario_limits_suite();  // test_scenario_limits.cpp: input bounds, bus ids
Suite* scenario_keys_suite();    // test_scenario_keys.cpp: [network] key_file, the key file format

// Field-by-field differences ("uavs[3].airframe.cd0: 0.05 != 0.06"), exact comparison.
std::vector<std::string> diff_plant(const fcswarm::PlantConfig& a, const fcswarm::PlantConfig& b);
// Names of the fc_controller_params fields that differ ("switching.delta_s"); the
// neighbour lists are compared as sets of (id, weight).
std::vector<std::string> diff_params(const fc_controller_params& a, const fc_controller_params& b);

// The whole text of a file.
std::string read_text(const std::string& path);
// "a; b; c" (for assertion messages).
std::string joined(const std::vector<std::string>& v);

#endif
