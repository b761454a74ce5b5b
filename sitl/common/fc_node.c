/* fc_node: one UAV's controller step between LCM messages (fc_node.h). */
#include "fc_node.h"

#include <string.h>

fc_status fc_node_init(fc_node *n, const fc_controller_params *p, fc_vec3 p0, fc_vec3 q0)
{
    memset(n, 0, sizeof *n);
    n->id = (int32_t)p->id;
    return fc_controller_init(&n->ctl, p, p0, q0);
}

int fc_node_slot(const fc_node *n, int32_t sender)
{
    int j;
    for (j = 0; j < n->ctl.p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j) {
        if ((int32_t)n->ctl.p.neighbour_ids[j] == sender) {
            return j;
        }
    }
    return -1;
}

static int hist_index(uint32_t step)
{
    return (int)(step % FC_NODE_HISTORY);
}

bool fc_step_after(uint32_t a, uint32_t b)
{
    return a - b - 1u < 0x7fffffffu;
}

int fc_node_put_neighbour(fc_node *n, const fcswarm_neighbour_t *m)
{
    int slot = fc_node_slot(n, m->id);
    int h;
    if (slot < 0) {
        return -1;
    }
    h = hist_index((uint32_t)m->step);
    /* never replace a newer message by an older one of the same ring slot */
    if (n->have[slot][h] && fc_step_after(n->hist[slot][h].step, (uint32_t)m->step)) {
        return slot;
    }
    fc_neighbour_from_msg(m, &n->hist[slot][h]);
    n->have[slot][h] = true;
    return slot;
}

bool fc_node_has_neighbour(const fc_node *n, int slot, uint32_t step)
{
    int h;
    if (slot < 0 || slot >= FC_MAX_NEIGHBOURS) {
        return false;
    }
    h = hist_index(step);
    return n->have[slot][h] && n->hist[slot][h].step == step;
}

void fc_node_compute(fc_node *n, const fcswarm_sensors_t *s, const fcswarm_target_t *t,
                     fcswarm_neighbour_t *nbr_out, fcswarm_telemetry_t *tel_out,
                     fcswarm_command_t *cmd_out)
{
    fc_neighbour_msg in[FC_MAX_NEIGHBOURS], out;
    fc_sensors sens;
    fc_telemetry tel;
    uint32_t k = (uint32_t)s->step;
    int j, h, m = 0;

    fc_sensors_from_msgs(s, t, &sens);
    /* per neighbour, in the order of the list: its newest message of a step before k
     * (serial numbers: the smallest age k - step modulo 2^32 in 1 .. 2^31 - 1) */
    for (j = 0; j < n->ctl.p.n_neighbours && j < FC_MAX_NEIGHBOURS; ++j) {
        int best = -1;
        for (h = 0; h < FC_NODE_HISTORY; ++h) {
            uint32_t age = k - n->hist[j][h].step;
            if (n->have[j][h] && age - 1u < 0x7fffffffu &&
                (best < 0 || age < k - n->hist[j][best].step)) {
                best = h;
            }
        }
        if (best >= 0) {
            in[m++] = n->hist[j][best];
        }
    }
    memset(&tel, 0, sizeof tel);
    (void)fc_controller_step(&n->ctl, &sens, m > 0 ? in : NULL, m, &tel);
    tel.step = k; /* also on the non-finite-sensor path */
    fc_controller_message(&n->ctl, &out);
    fc_neighbour_to_msg(&out, s->utime, nbr_out);
    fc_telemetry_to_msg(&tel, &n->ctl.p, n->id, s->utime, tel_out);
    fc_command_to_msg(&tel, n->id, s->utime, cmd_out);
}
