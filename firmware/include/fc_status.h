/*
 * fc_status: status codes of every *_init (one per invalid parameter field, so
 * an integrator learns which field is wrong) and of fc_controller_step.
 * fc_status_name() gives the code's name; fc_status_field() the parameter it blames.
 */
#ifndef FC_STATUS_H
#define FC_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

#define FC_STATUS_LIST(X)                                                         \
    X(FC_OK, "")                                                                  \
    /* controller-level */                                                        \
    X(FC_ERR_NULL, "(null pointer)")                                              \
    X(FC_ERR_DT, "dt")                                                            \
    X(FC_ERR_ROLE, "role")                                                        \
    X(FC_ERR_TARGET_ACCESS, "hears_target")                                       \
    X(FC_ERR_N_NEIGHBOURS, "n_neighbours")                                        \
    X(FC_ERR_NEIGHBOUR_ID, "neighbour_ids")                                       \
    X(FC_ERR_NEIGHBOUR_WEIGHT, "neighbour_weights")                               \
    X(FC_ERR_TARGET_WEIGHT, "target_weight")                                      \
    X(FC_ERR_MAX_AGE, "max_neighbour_age")                                        \
    X(FC_ERR_INITIAL_STATE, "initial state (p0, q0)")                             \
    /* formation */                                                               \
    X(FC_ERR_FORM_RADIUS, "formation.radius")                                     \
    X(FC_ERR_FORM_RATE, "formation.rate")                                         \
    X(FC_ERR_FORM_PHASE, "formation.phase")                                       \
    X(FC_ERR_FORM_HEIGHT, "formation.height")                                     \
    /* dfte */                                                                    \
    X(FC_ERR_DFTE_SIGMA0, "dfte.sigma0")                                          \
    X(FC_ERR_DFTE_KP, "dfte.kp (m1 / m3)")                                        \
    X(FC_ERR_DFTE_KV, "dfte.kv (m2 / m4)")                                        \
    /* fteso */                                                                   \
    X(FC_ERR_FTESO_KAPPA, "fteso.kappa")                                          \
    X(FC_ERR_FTESO_K1, "fteso.k1")                                                \
    X(FC_ERR_FTESO_K2, "fteso.k2")                                                \
    X(FC_ERR_FTESO_K3, "fteso.k3")                                                \
    X(FC_ERR_FTESO_INPUT, "fteso.input")                                          \
    /* nitsm */                                                                   \
    X(FC_ERR_NITSM_BETA1, "nitsm.beta1")                                          \
    X(FC_ERR_NITSM_BETA2, "nitsm.beta2")                                          \
    X(FC_ERR_NITSM_L3, "nitsm.l3")                                                \
    X(FC_ERR_NITSM_L4, "nitsm.l4")                                                \
    X(FC_ERR_NITSM_INTEGRAL, "nitsm.integral")                                    \
    /* switching */                                                               \
    X(FC_ERR_SW_LAW, "switching.law")                                             \
    X(FC_ERR_SW_SIGMA1, "switching.sigma1")                                       \
    X(FC_ERR_SW_SIGMA2, "switching.sigma2")                                       \
    X(FC_ERR_SW_L1_INIT, "switching.l1_init")                                     \
    X(FC_ERR_SW_W1, "switching.w1")                                               \
    X(FC_ERR_SW_V1, "switching.v1")                                               \
    X(FC_ERR_SW_CHI, "switching.chi")                                             \
    X(FC_ERR_SW_EPSILON, "switching.epsilon")                                     \
    X(FC_ERR_SW_DELTA_S, "switching.delta_s")                                     \
    X(FC_ERR_SW_ADAPT, "switching.adaptation")                                    \
    X(FC_ERR_SW_LEAK, "switching.leak_rate")                                      \
    X(FC_ERR_SW_L1_MAX, "switching.l1_max")                                       \
    X(FC_ERR_SW_STA_GAINS, "switching.sta_gains")                                 \
    /* alloc */                                                                   \
    X(FC_ERR_AL_MASS, "alloc.mass")                                               \
    X(FC_ERR_AL_GRAVITY, "alloc.gravity")                                         \
    X(FC_ERR_AL_RHO, "alloc.rho")                                                 \
    X(FC_ERR_AL_AREA, "alloc.wing_area")                                          \
    X(FC_ERR_AL_CL_ALPHA, "alloc.cl_alpha")                                       \
    X(FC_ERR_AL_CL0, "alloc.cl0")                                                 \
    X(FC_ERR_AL_CD0, "alloc.cd0")                                                 \
    X(FC_ERR_AL_GEOMETRY, "alloc.chord/span")                                     \
    X(FC_ERR_AL_THRUST_LIMITS, "alloc.thrust_min/thrust_max")                     \
    X(FC_ERR_AL_ALPHA_LIMIT, "alloc.alpha_max")                                   \
    X(FC_ERR_AL_PHI_LIMIT, "alloc.phi_max")                                       \
    X(FC_ERR_AL_MODE, "alloc.mode")                                               \
    X(FC_ERR_AL_ITERATIONS, "alloc.iterations")                                   \
    X(FC_ERR_AL_MIN_AIRSPEED, "alloc.min_airspeed")                               \
    /* step-time statuses (not init errors) */                                    \
    X(FC_WARN_SENSOR_NONFINITE, "sensors")                                        \
    X(FC_WARN_TARGET_MISSING, "target")                                           \
    X(FC_WARN_STEP_ORDER, "sensors.step")                                         \
    X(FC_ERR_NOT_INITIALISED, "(controller not initialised)")                   \
    /* issue 8: misuse, plausibility, recovery (appended: the codes above keep */ \
    /* their values in logs) */                                                   \
    X(FC_ERR_ID, "id")                                                            \
    X(FC_ERR_N_MESSAGES, "n (neighbour message count)")                           \
    X(FC_ERR_NO_PENDING_LAW, "(commit without a law of this step)")               \
    X(FC_ERR_U_ACH, "u_ach")                                                      \
    X(FC_WARN_SENSOR_IMPLAUSIBLE, "sensors (outside the plausibility bounds)")    \
    X(FC_WARN_STATE_RESET, "internal state (a non-finite block re-initialised)")

typedef enum {
#define FC_STATUS_ENUM(name, field) name,
    FC_STATUS_LIST(FC_STATUS_ENUM)
#undef FC_STATUS_ENUM
    FC_STATUS_COUNT
} fc_status;

/* Name of the code, e.g. "FC_ERR_DFTE_SIGMA0"; "FC_STATUS_UNKNOWN" if out of range. */
const char *fc_status_name(fc_status s);
/* The parameter field the code blames, e.g. "dfte.sigma0"; "" for FC_OK. */
const char *fc_status_field(fc_status s);

#ifdef __cplusplus
}
#endif

#endif /* FC_STATUS_H */
