// keys: [network] key_file of a scenario (sitl/common/fc_keyfile.h for the file itself).
#ifndef FCSWARM_SCENARIO_KEYS_HPP
#define FCSWARM_SCENARIO_KEYS_HPP

#include <string>

namespace fcswarm {
namespace keys {

// The key file of a scenario: override (LoadOptions::key_file, as given) if not empty,
// else value ([network] key_file) relative to the scenario file's directory (an absolute
// one as it is), "" if neither is given; checked now: it must load (fc_keyfile_load).
// Throws ScenarioError "scenario_file:network.key_file: <the key file's file:line:
// message>" (key FCSWARM_KEY_FILE for the override). The key itself is not kept: each
// process that signs reads the file again.
std::string resolve_key_file(const std::string& scenario_file, const std::string& value,
                             const std::string& override_path);

}  // namespace keys
}  // namespace fcswarm

#endif
