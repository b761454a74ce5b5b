/* fc_rx: checked decoding of every SITL message (fc_rx.h). */
#include "fc_rx.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fc_bus.h"

#include "fcswarm_command_t.h"
#include "fcswarm_hello_t.h"
#include "fcswarm_neighbour_t.h"
#include "fcswarm_node_config_t.h"
#include "fcswarm_resend_t.h"
#include "fcswarm_ready_t.h"
#include "fcswarm_run_info_t.h"
#include "fcswarm_sensors_t.h"
#include "fcswarm_shutdown_t.h"
#include "fcswarm_target_t.h"
#include "fcswarm_telemetry_t.h"
#include "fcswarm_truth_t.h"
#include "fcswarm_uav_truth_t.h"

/* One field of a type as encoded by LCM (big-endian, no padding): kind, then either a
 * fixed element count n or, for `T x[count]`, the index of the earlier int32 field of
 * the same table that holds the count (len_from >= 0). Kinds: b int8/boolean, h int16,
 * i int32, l int64, f float, d double, s string (int32 length with its NUL, then the
 * bytes), u a nested uav_truth_t (its own table, no fingerprint). The tables are the
 * .lcm files of lcmtypes/ in field order; tests/sitl/runtime/test_rx.c checks each
 * against the generated encoder. */
typedef struct {
    char kind;
    unsigned char n;
    signed char len_from;
} field;

#define F(k, n) {k, n, -1}
#define V(k, i) {k, 0, i}
#define END {0, 0, -1}

static const field t_hello[] = {F('l', 1), F('i', 1), END};
static const field t_ready[] = {F('l', 1), F('i', 1), F('i', 1), END};
static const field t_command[] = {F('l', 1), F('i', 2), F('f', 3), F('i', 2), END};
static const field t_telemetry[] = {F('l', 1), F('i', 4), F('f', 33), F('f', 3), F('i', 10),
                                    F('h', 1), F('i', 8), F('h', 8), F('i', 32) /* link_* */,
                                    F('b', 1) /* auth_on */, F('i', 12) /* auth_bad_tag .. auth_wrong_sender */, END};
static const field t_uav_truth[] = {F('i', 1),  F('d', 3), F('d', 3), F('d', 3), F('d', 15),
                                    F('d', 4),  F('d', 5), F('d', 12), F('b', 2), END};
static const field t_truth[] = {F('l', 1), F('i', 1), F('d', 1), F('i', 1), V('u', 3), F('d', 9), END};
static const field t_run_info[] = {
    F('l', 1), F('b', 1), F('s', 1), F('s', 1), F('l', 1), F('d', 2), F('i', 1) /* 6: n_uavs */,
    V('i', 6), V('b', 6), F('i', 1) /* 9: n_edges */, V('i', 9), V('i', 9), V('d', 9),
    F('d', 6), F('b', 1), F('s', 1), END};
static const field t_shutdown[] = {F('l', 1), F('i', 1), F('s', 1), END};
static const field t_config[] = {
    F('l', 1), F('i', 2), F('b', 1), F('f', 1), F('i', 1), F('i', 1) /* 5: n_slots */,
    V('i', 5), V('f', 5), F('i', 1) /* 8: n_reals */, V('f', 8), F('i', 1) /* 10: n_integers */,
    V('l', 10), F('f', 6), F('d', 1), F('b', 1), F('l', 1) /* start_step */, F('b', 1) /* realtime */,
    F('l', 1) /* net_seed */, F('d', 4), F('i', 1) /* 19: net_n_outages */, V('i', 19), V('i', 19),
    V('l', 19), V('l', 19), F('i', 1) /* 24: net_n_crashes */, V('i', 24), V('l', 24), V('l', 24),
    END};
static const field t_sensors[] = {F('l', 1), F('i', 2), F('d', 1), F('f', 9), END};
static const field t_target[] = {F('l', 1), F('i', 1), F('d', 1), F('f', 6), END};
static const field t_neighbour[] = {F('l', 1), F('i', 2), F('b', 1), F('f', 27), F('i', 1) /* epoch */,
                                    F('b', 16) /* tag */, END};
static const field t_resend[] = {F('l', 1), F('i', 2), END};

typedef struct {
    const char *name;
    const field *fields;
    int64_t (*hash)(void);
    int finite; /* every float/double must be finite: the types a process acts on */
} type_info;

static const type_info k_types[FC_MSG_COUNT] = {
    [FC_MSG_HELLO] = {"hello_t", t_hello, __fcswarm_hello_t_get_hash, 0},
    [FC_MSG_READY] = {"ready_t", t_ready, __fcswarm_ready_t_get_hash, 0},
    [FC_MSG_COMMAND] = {"command_t", t_command, __fcswarm_command_t_get_hash, 1},
    /* telemetry and truth record what the firmware and the plant computed, non-finite
     * values included (a diverging run); their receiver (the logger) acts on nothing */
    [FC_MSG_TELEMETRY] = {"telemetry_t", t_telemetry, __fcswarm_telemetry_t_get_hash, 0},
    [FC_MSG_TRUTH] = {"truth_t", t_truth, __fcswarm_truth_t_get_hash, 0},
    [FC_MSG_RUN_INFO] = {"run_info_t", t_run_info, __fcswarm_run_info_t_get_hash, 0},
    [FC_MSG_SHUTDOWN] = {"shutdown_t", t_shutdown, __fcswarm_shutdown_t_get_hash, 0},
    [FC_MSG_CONFIG] = {"node_config_t", t_config, __fcswarm_node_config_t_get_hash, 1},
    [FC_MSG_SENSORS] = {"sensors_t", t_sensors, __fcswarm_sensors_t_get_hash, 1},
    [FC_MSG_TARGET] = {"target_t", t_target, __fcswarm_target_t_get_hash, 1},
    /* the firmware never publishes a non-finite message (fc_controller_message of a
     * state it keeps finite), so a NaN here is never a neighbour's */
    [FC_MSG_NEIGHBOUR] = {"neighbour_t", t_neighbour, __fcswarm_neighbour_t_get_hash, 1},
    [FC_MSG_RESEND] = {"resend_t", t_resend, __fcswarm_resend_t_get_hash, 0},
};

static const char *const k_reasons[FC_RX_REASONS] = {
    "ok", "fingerprint", "truncated", "trailing", "length", "nonfinite", "step", "id", "channel", "notag", "badtag"};

static uint64_t be_uint(const unsigned char *p, size_t n)
{
    uint64_t v = 0;
    size_t i;
    for (i = 0; i < n; ++i) {
        v = (v << 8) | p[i];
    }
    return v;
}

static size_t kind_size(char kind)
{
    switch (kind) {
    case 'b': return 1;
    case 'h': return 2;
    case 'i':
    case 'f': return 4;
    case 'l':
    case 'd': return 8;
    default: return 0;
    }
}

static int finite_at(char kind, const unsigned char *p)
{
    if (kind == 'f') {
        uint32_t u = (uint32_t)be_uint(p, 4);
        float f;
        memcpy(&f, &u, sizeof f);
        return isfinite(f);
    }
    if (kind == 'd') {
        uint64_t u = be_uint(p, 8);
        double d;
        memcpy(&d, &u, sizeof d);
        return isfinite(d);
    }
    return 1;
}

/* Size of a table without variable parts or nested types (0 if it has any). */
static size_t fixed_size(const field *f)
{
    size_t s = 0;
    for (; f->kind != 0; ++f) {
        const size_t es = kind_size(f->kind);
        if (f->len_from >= 0 || es == 0) {
            return 0;
        }
        s += es * f->n;
    }
    return s;
}

/* The finiteness of one element of a table without variable parts (uav_truth_t). */
static int element_finite(const field *f, const unsigned char *p)
{
    for (; f->kind != 0; ++f) {
        const size_t es = kind_size(f->kind);
        size_t k;
        for (k = 0; k < f->n; ++k, p += es) {
            if (!finite_at(f->kind, p)) {
                return 0;
            }
        }
    }
    return 1;
}

#define MAX_FIELDS 32 /* longest table: t_config, 23 entries */

/* Walks the fields of f from *pos. */
static fc_rx_reason walk(const field *f, const unsigned char *b, size_t len, size_t *pos, int finite)
{
    int64_t vals[MAX_FIELDS];
    int i;
    for (i = 0; f[i].kind != 0 && i < MAX_FIELDS; ++i) {
        const char kind = f[i].kind;
        int64_t n = f[i].len_from >= 0 ? vals[(int)f[i].len_from] : (int64_t)f[i].n;
        size_t es, k;
        vals[i] = 0;
        if (n < 0) {
            return FC_RX_LENGTH;
        }
        if (kind == 's') {
            for (k = 0; k < (size_t)n; ++k) {
                int64_t sl;
                if (len - *pos < 4) {
                    return FC_RX_TRUNCATED;
                }
                sl = (int32_t)(uint32_t)be_uint(b + *pos, 4);
                *pos += 4;
                if (sl < 1 || (uint64_t)sl > len) {
                    return FC_RX_LENGTH; /* no room for its NUL, or more than the datagram */
                }
                if ((size_t)sl > len - *pos) {
                    return FC_RX_TRUNCATED;
                }
                if (b[*pos + (size_t)sl - 1] != 0) {
                    return FC_RX_LENGTH;
                }
                *pos += (size_t)sl;
            }
            continue;
        }
        es = kind == 'u' ? fixed_size(t_uav_truth) : kind_size(kind);
        /* n < 2^31 and es <= 366: the product fits 64 bits; no int arithmetic here */
        if ((uint64_t)n * es > len) {
            return FC_RX_LENGTH;
        }
        if ((size_t)n * es > len - *pos) {
            return FC_RX_TRUNCATED;
        }
        if (kind == 'i' && n == 1) {
            vals[i] = (int32_t)(uint32_t)be_uint(b + *pos, 4);
        }
        if (finite) {
            for (k = 0; k < (size_t)n; ++k) {
                const unsigned char *e = b + *pos + k * es;
                if (kind == 'u' ? !element_finite(t_uav_truth, e) : !finite_at(kind, e)) {
                    return FC_RX_NONFINITE;
                }
            }
        }
        *pos += (size_t)n * es;
    }
    return FC_RX_OK;
}

fc_rx_reason fc_rx_check(fc_msg_type type, const void *buf, size_t len)
{
    const unsigned char *b = (const unsigned char *)buf;
    const type_info *t;
    size_t pos = 8;
    fc_rx_reason r;
    if ((unsigned)type >= FC_MSG_COUNT || (buf == NULL && len > 0)) {
        return FC_RX_FINGERPRINT;
    }
    t = &k_types[type];
    if (len < 8) {
        return FC_RX_TRUNCATED;
    }
    if (be_uint(b, 8) != (uint64_t)t->hash()) {
        return FC_RX_FINGERPRINT;
    }
    r = walk(t->fields, b, len, &pos, t->finite);
    if (r != FC_RX_OK) {
        return r;
    }
    return pos == len ? FC_RX_OK : FC_RX_TRAILING;
}

static int decode(fc_msg_type type, const void *buf, int len, void *out)
{
    switch (type) {
    case FC_MSG_HELLO: return fcswarm_hello_t_decode(buf, 0, len, (fcswarm_hello_t *)out);
    case FC_MSG_READY: return fcswarm_ready_t_decode(buf, 0, len, (fcswarm_ready_t *)out);
    case FC_MSG_COMMAND: return fcswarm_command_t_decode(buf, 0, len, (fcswarm_command_t *)out);
    case FC_MSG_TELEMETRY: return fcswarm_telemetry_t_decode(buf, 0, len, (fcswarm_telemetry_t *)out);
    case FC_MSG_TRUTH: return fcswarm_truth_t_decode(buf, 0, len, (fcswarm_truth_t *)out);
    case FC_MSG_RUN_INFO: return fcswarm_run_info_t_decode(buf, 0, len, (fcswarm_run_info_t *)out);
    case FC_MSG_SHUTDOWN: return fcswarm_shutdown_t_decode(buf, 0, len, (fcswarm_shutdown_t *)out);
    case FC_MSG_CONFIG: return fcswarm_node_config_t_decode(buf, 0, len, (fcswarm_node_config_t *)out);
    case FC_MSG_SENSORS: return fcswarm_sensors_t_decode(buf, 0, len, (fcswarm_sensors_t *)out);
    case FC_MSG_TARGET: return fcswarm_target_t_decode(buf, 0, len, (fcswarm_target_t *)out);
    case FC_MSG_NEIGHBOUR: return fcswarm_neighbour_t_decode(buf, 0, len, (fcswarm_neighbour_t *)out);
    case FC_MSG_RESEND: return fcswarm_resend_t_decode(buf, 0, len, (fcswarm_resend_t *)out);
    case FC_MSG_COUNT: break;
    }
    return -1;
}

void fc_rx_release(fc_msg_type type, void *out)
{
    switch (type) {
    case FC_MSG_TRUTH: (void)fcswarm_truth_t_decode_cleanup((fcswarm_truth_t *)out); break;
    case FC_MSG_RUN_INFO: (void)fcswarm_run_info_t_decode_cleanup((fcswarm_run_info_t *)out); break;
    case FC_MSG_SHUTDOWN: (void)fcswarm_shutdown_t_decode_cleanup((fcswarm_shutdown_t *)out); break;
    case FC_MSG_CONFIG: (void)fcswarm_node_config_t_decode_cleanup((fcswarm_node_config_t *)out); break;
    default: break;
    }
}

fc_rx_reason fc_rx_decode(fc_msg_type type, const void *buf, size_t len, void *out, fc_rx_counts *c)
{
    fc_rx_reason r = len > (size_t)INT32_MAX ? FC_RX_LENGTH : fc_rx_check(type, buf, len);
    if (r == FC_RX_OK && decode(type, buf, (int)len, out) != (int)len) {
        /* the walk accepted what the generated decoder refuses: the tables and lcmtypes/
         * disagree (test_rx.c checks they never do) */
        fc_rx_release(type, out);
        r = FC_RX_LENGTH;
    }
    if (c != NULL) {
        if (r == FC_RX_OK) {
            ++c->accepted;
        } else {
            ++c->rejected[r];
        }
    }
    return r;
}

void fc_rx_reject(fc_rx_counts *c, fc_rx_reason reason)
{
    if (c != NULL && c->accepted > 0) {
        --c->accepted;
    }
    fc_rx_count(c, reason);
}

void fc_rx_count(fc_rx_counts *c, fc_rx_reason reason)
{
    if (c != NULL && reason > FC_RX_OK && reason < FC_RX_REASONS) {
        ++c->rejected[reason];
    }
}

uint64_t fc_rx_total_rejected(const fc_rx_counts *c)
{
    uint64_t s = 0;
    int r;
    for (r = 1; r < FC_RX_REASONS; ++r) {
        s += c->rejected[r];
    }
    return s;
}

const char *fc_rx_reason_name(fc_rx_reason r)
{
    return (unsigned)r < FC_RX_REASONS ? k_reasons[r] : "?";
}

const char *fc_msg_type_name(fc_msg_type t)
{
    return (unsigned)t < FC_MSG_COUNT ? k_types[t].name : "?";
}

/* channel == prefix followed by a decimal id 1 .. FC_BUS_MAX_ID, nothing else */
static int per_uav(const char *channel, const char *prefix)
{
    const size_t n = strlen(prefix);
    const char *p = channel + n;
    long id = 0;
    if (strncmp(channel, prefix, n) != 0 || *p < '1' || *p > '9') {
        return 0;
    }
    for (; *p >= '0' && *p <= '9' && id <= FC_BUS_MAX_ID; ++p) {
        id = id * 10 + (*p - '0');
    }
    return *p == '\0' && id <= FC_BUS_MAX_ID;
}

int fc_rx_type_of_channel(const char *channel)
{
    static const struct {
        const char *name;
        fc_msg_type type;
    } fixed[] = {{FC_CH_HELLO, FC_MSG_HELLO},         {FC_CH_READY, FC_MSG_READY},
                 {FC_CH_CMD, FC_MSG_COMMAND},         {FC_CH_TEL, FC_MSG_TELEMETRY},
                 {FC_CH_TRUTH, FC_MSG_TRUTH},         {FC_CH_RUN_INFO, FC_MSG_RUN_INFO},
                 {FC_CH_SHUTDOWN, FC_MSG_SHUTDOWN}},
      prefixed[] = {{FC_CH_CONFIG, FC_MSG_CONFIG},
                    {FC_CH_SENSORS, FC_MSG_SENSORS},
                    {FC_CH_TARGET, FC_MSG_TARGET},
                    {FC_CH_NBR, FC_MSG_NEIGHBOUR},
                    {FC_CH_RESEND, FC_MSG_RESEND}};
    size_t i;
    if (channel == NULL) {
        return -1;
    }
    for (i = 0; i < sizeof fixed / sizeof fixed[0]; ++i) {
        if (strcmp(channel, fixed[i].name) == 0) {
            return (int)fixed[i].type;
        }
    }
    for (i = 0; i < sizeof prefixed / sizeof prefixed[0]; ++i) {
        if (per_uav(channel, prefixed[i].name)) {
            return (int)prefixed[i].type;
        }
    }
    return -1;
}

void fc_rx_format(const fc_rx_counts *c, char *out, size_t outlen)
{
    size_t len;
    int r, w;
    if (outlen == 0) {
        return;
    }
    w = snprintf(out, outlen, "rx accepted=%llu rejected=%llu", (unsigned long long)c->accepted,
                 (unsigned long long)fc_rx_total_rejected(c));
    len = w > 0 ? (size_t)w : 0;
    for (r = 1; r < FC_RX_REASONS && len < outlen; ++r) {
        w = snprintf(out + len, outlen - len, " %s=%llu", k_reasons[r],
                     (unsigned long long)c->rejected[r]);
        len += w > 0 ? (size_t)w : 0;
    }
}

size_t fc_rx_fixed_size(fc_msg_type type)
{
    size_t s;
    if ((unsigned)type >= FC_MSG_COUNT) {
        return 0;
    }
    s = fixed_size(k_types[type].fields);
    return s > 0 ? s + 8 : 0;
}
