// The parameter mapping of the scenario loader: the rows of firmware/include/
// fc_param_table.h as data (the [controller.x] key of each fc_controller_params field,
// its type, range and status), read from the file, named in refusals, printed as the
// README's schema and the presets' JSON. Internal to sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_PARAMS_HPP
#define FCSWARM_SCENARIO_PARAMS_HPP

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include "fc_controller.h"
#include "table.hpp"

namespace fcswarm::reader {

// One row of fc_param_table.h: what the loader, status_key and the README's schema need.
struct ParamRow {
    const char* name;     // switching_l1_init
    const char* path;     // "switching.l1_init" (fc_status_field)
    char kind;            // 'F', 'I', 'U', 'E', 'B'
    bool from_file;       // load FILE: read at key by read_controller
    std::string key;      // "controller.switching.l1_init"
    std::vector<std::string> choices;  // E rows: the file's strings of 0, 1, ...
    Range range;          // FLT_MAX ends are unbounded
    fc_status status;     // FC_OK for B rows (never invalid)
    void* (*field)(fc_controller_params&);
    std::string value(const fc_controller_params& p) const;  // the field, in the file's terms

    std::string table() const { return key.substr(0, key.rfind('.')); }  // "controller.switching"
    std::string leaf() const { return key.substr(key.rfind('.') + 1); }   // "l1_init"
};

// Every row, in table order.
const std::vector<ParamRow>& param_rows();

// The keys of one [controller.x] table: its rows' leaves (FILE and SET), then extra.
std::vector<std::string> table_keys(const std::string& table, std::initializer_list<const char*> extra = {});

// Reads every FILE row of [controller.x] from t into p: floats in single precision
// within the row's range, integers within theirs, enums by name.
void read_param_rows(const Table& t, const std::string& table, fc_controller_params& p);

// The TOML key an fc_controller_init status blames (fc_status_field in the file's terms):
// the key of its fc_param_table.h row, or a topology key.
std::string status_key(fc_status st, std::size_t uav, bool leader, fc_switching_law law);

}  // namespace fcswarm::reader

#endif
