// [controller]: the preset, the controller's model of the airframe and its limits, every
// [controller.x] table, the gains set by rule, the E21 bound. Internal to
// sitl/scenario/src.
#ifndef FCSWARM_SCENARIO_CONTROLLER_HPP
#define FCSWARM_SCENARIO_CONTROLLER_HPP

#include "fc_controller.h"
#include "fcswarm/scenario.hpp"
#include "sections.hpp"
#include "table.hpp"

namespace fcswarm::reader {

// The parameters every UAV shares, before its identity, role, topology and formation.
struct ControllerBase {
    fc_controller_params p;  // everything but identity, role, topology, formation
    float m1, m2, m3, m4;    // DFTE gains: leaders m1, m2; followers m3, m4
};

// [controller] c, with the nominal airframe af (cl_alpha_per_deg as the file gives it),
// the limits lim and the step dt_s; preset receives the preset it names.
ControllerBase read_controller(const Table& c, const Airframe& af, double cl_alpha_per_deg, const Limits& lim,
                               double dt_s, ControllerPreset& preset);

}  // namespace fcswarm::reader

#endif
