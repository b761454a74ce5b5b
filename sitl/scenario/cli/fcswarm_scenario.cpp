// fcswarm-scenario: check or summarise a scenario file.
//   fcswarm-scenario check [--allow-large] FILE   exit 0 and a one-line summary on stdout,
//                                 or exit 1 and the error ("file:key: what is wrong") on
//                                 stderr: everything a run (batch or multi-process) would
//                                 refuse, the input limits and the bus id range included
//   fcswarm-scenario dump [--allow-large] FILE    the JSON summary (name, dt, duration,
//                                 seed, UAVs with roles, hears_target and neighbours,
//                                 edges) on stdout
// --allow-large (or FCSWARM_ALLOW_LARGE=1): lift the file, line, step and log-size limits
// (sitl/scenario/README.md "Limits"). Exit 2 for a usage error.
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "fcswarm/scenario.hpp"

int main(int argc, char** argv)
{
    fcswarm::LoadOptions opt = fcswarm::LoadOptions::from_environment();
    int file = 2;
    if (argc == 4 && std::strcmp(argv[2], "--allow-large") == 0) {
        opt.allow_large = true;
        file = 3;
    }
    if (argc != file + 1 || (std::strcmp(argv[1], "check") != 0 && std::strcmp(argv[1], "dump") != 0)) {
        std::cerr << "usage: fcswarm-scenario check|dump [--allow-large] FILE\n";
        return 2;
    }
    const std::string cmd = argv[1];
    try {
        const fcswarm::Scenario s = fcswarm::load_scenario(argv[file], opt);
        if (cmd == "check")
            std::cout << "ok " << fcswarm::scenario_summary_line(s) << "\n";
        else
            std::cout << fcswarm::scenario_summary_json(s) << "\n";
    } catch (const fcswarm::ScenarioError& e) {
        std::cerr << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << argv[file] << ": " << e.what() << "\n";
        return 1;
    }
    return std::cout.good() ? 0 : 1;
}
