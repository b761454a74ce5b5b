// fcswarm-scenario: check or summarise a scenario file.
//   fcswarm-scenario check FILE   exit 0 and a one-line summary on stdout, or exit 1 and
//                                 the error ("file:key: what is wrong") on stderr
//   fcswarm-scenario dump FILE    the JSON summary (name, dt, duration, seed, UAVs with
//                                 roles, hears_target and neighbours, edges) on stdout
//   fcswarm-scenario schema       the parameter tables of sitl/scenario/README.md (markdown,
//                                 from firmware/include/fc_param_table.h)
// Exit 2 for a usage error.
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "fcswarm/scenario.hpp"

int main(int argc, char** argv)
{
    if (argc == 2 && std::strcmp(argv[1], "schema") == 0) {
        std::cout << fcswarm::controller_schema_markdown();
        return std::cout.good() ? 0 : 1;
    }
    if (argc != 3 || (std::strcmp(argv[1], "check") != 0 && std::strcmp(argv[1], "dump") != 0)) {
        std::cerr << "usage: fcswarm-scenario check|dump FILE | schema\n";
        return 2;
    }
    const std::string cmd = argv[1];
    try {
        const fcswarm::Scenario s = fcswarm::load_scenario(argv[2]);
        if (cmd == "check")
            std::cout << "ok " << fcswarm::scenario_summary_line(s) << "\n";
        else
            std::cout << fcswarm::scenario_summary_json(s) << "\n";
    } catch (const fcswarm::ScenarioError& e) {
        std::cerr << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << argv[2] << ": " << e.what() << "\n";
        return 1;
    }
    return std::cout.good() ? 0 : 1;
}
