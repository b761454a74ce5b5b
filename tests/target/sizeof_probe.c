/* sizeof of the module's structs on the compiling core, read back by
 * tests/target/size_report.py with `nm -S` (each array is as large as its struct). */
#include "fc_controller.h"

char fcv_sizeof_fc_controller[sizeof(fc_controller)];
char fcv_sizeof_fc_controller_params[sizeof(fc_controller_params)];
char fcv_sizeof_fc_telemetry[sizeof(fc_telemetry)];
char fcv_sizeof_fc_neighbour_msg[sizeof(fc_neighbour_msg)];
char fcv_sizeof_fc_sensors[sizeof(fc_sensors)];
