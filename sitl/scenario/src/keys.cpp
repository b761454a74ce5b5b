// keys: [network] key_file of a scenario (keys.hpp).
#include "keys.hpp"

#include <cstdint>

#include "fc_keyfile.h"
#include "fcswarm/scenario.hpp"

namespace fcswarm {
namespace keys {

std::string resolve_key_file(const std::string& scenario_file, const std::string& value,
                             const std::string& override_path)
{
    const std::string key = override_path.empty() ? "network.key_file" : "FCSWARM_KEY_FILE";
    std::string path = override_path.empty() ? value : override_path;
    if (path.empty()) return "";
    if (override_path.empty() && value[0] != '/') {
        const std::string::size_type slash = scenario_file.rfind('/');
        if (slash != std::string::npos) path = scenario_file.substr(0, slash + 1) + value;
    }
    std::uint8_t master[FC_AUTH_KEY_BYTES];
    char err[512];
    const int rc = fc_keyfile_load(path.c_str(), master, err, sizeof err);
    fc_keyfile_wipe(master, sizeof master);
    if (rc != 0) throw ScenarioError(scenario_file, key, err);
    return path;
}

}  // namespace keys
}  // namespace fcswarm
