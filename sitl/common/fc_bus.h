/*
 * fc_bus: the bus layout of the multi-process SITL (sitl/common/PROTOCOL.md).
 *
 * `--bus URL` is a base URL udpm://GROUP:PORT[?options], GROUP = A.B.C.D. One LCM udpm
 * group per traffic class and UAV is derived from it; the class is the port, the UAV the
 * address (the id's two bytes, in A.B.0.0/16):
 *
 *   control            A.B.C.D          PORT      hello, ready, telemetry (with the
 *                                                  command), truth, run_info, shutdown:
 *                                                  the plant (and a logger, if any)
 *   inbound of UAV i   A.B.(i/256).(i%256) PORT + 1  config, sensors, target, resend,
 *                                                  shutdown for UAV i: joined by UAV i only
 *   neighbour of UAV i A.B.(i/256).(i%256) PORT + 2  UAV i's neighbour messages: joined
 *                                                  by the UAVs whose neighbour list names i
 *
 * A receiver (fc_udpm.h) sets IP_MULTICAST_ALL = 0, so it gets the datagrams of the groups
 * it joined itself only, not of every group some socket of the host joined on its port
 * (Linux's default, which LCM's own receiver keeps: an LCM process on PORT + 1 receives
 * every UAV's inbound traffic). A run occupies the ports PORT .. PORT + FC_BUS_SPAN - 1
 * whatever GROUP is: two runs on one host need base ports at least FC_BUS_SPAN apart
 * (fc_bus_overlap). A.B = 224.0 is refused (224.0.0.0/24 is link-local control traffic).
 *
 * UAV ids on a bus are 1 .. FC_BUS_MAX_ID (the firmware's uint16 range). Options (`?ttl=0&recv_buf_size=...`) are
 * passed unchanged to every derived URL; without a recv_buf_size option,
 * recv_buf_size=FC_BUS_RECV_BUF is added (the kernel's default receive buffer of
 * ~200 kB overflows when a receiving thread is descheduled for a few ms at hundreds of
 * steps per second; the kernel caps the request at net.core.rmem_max). With `single`
 * set (the benchmark's comparison layout) every class maps to the base URL itself.
 */
#ifndef FC_BUS_H
#define FC_BUS_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FC_BUS_MAX_ID 65535
#define FC_BUS_INBOUND_PORT 1   /* PORT + this: every UAV's inbound group */
#define FC_BUS_NEIGHBOUR_PORT 2 /* PORT + this: every UAV's neighbour group */
#define FC_BUS_SPAN 3
#define FC_BUS_RECV_BUF 4194304 /* bytes, SO_RCVBUF asked for when the URL does not say */

/* Channels of the control group */
#define FC_CH_HELLO "FCS_HELLO"
#define FC_CH_READY "FCS_READY"
#define FC_CH_CMD "FCS_CMD"
#define FC_CH_TEL "FCS_TEL"
#define FC_CH_TRUTH "FCS_TRUTH"
#define FC_CH_RUN_INFO "FCS_RUN_INFO"
/* on the control group (for the log) and on every inbound group (for the nodes) */
#define FC_CH_SHUTDOWN "FCS_SHUTDOWN"
/* Per-UAV channels: prefix + id (fc_bus_channel) */
#define FC_CH_CONFIG "FCS_CONFIG_"   /* inbound group of the UAV */
#define FC_CH_SENSORS "FCS_SENSORS_" /* inbound group of the UAV */
#define FC_CH_TARGET "FCS_TARGET_"   /* inbound group of a UAV that hears the target */
#define FC_CH_NBR "FCS_NBR_"         /* neighbour group of the sending UAV */
#define FC_CH_RESEND "FCS_RESEND_"   /* inbound group of the UAV asked to send again */
/* Lost lockstep datagrams are asked for again after this long (wall clock), and again
 * every as long until the wait's own timeout (PROTOCOL.md, "Lost datagrams"). */
#define FC_RESEND_S 0.02

typedef enum {
    FC_BUS_CONTROL = 0,
    FC_BUS_INBOUND = 1,  /* of one UAV */
    FC_BUS_NEIGHBOUR = 2 /* outbound neighbour messages of one UAV */
} fc_bus_class;

typedef struct {
    char addr[16];    /* dotted quad of a multicast group, 224.0.0.0 .. 239.255.255.255 */
    int port;         /* base port */
    char options[224];/* the query string, '?' included (recv_buf_size always present) */
    bool single;      /* every class on the base URL (comparison layout) */
} fc_bus;

/* Parses a base URL. Returns 0, or -1 with a one-line message in err (which may be
 * NULL), e.g. "bus URL 'udpm://1.2.3.4:7667': 1.2.3.4 is not a multicast group". */
int fc_bus_parse(const char *url, fc_bus *bus, char *err, size_t errlen);

/* Port of a class (id ignored for FC_BUS_CONTROL); -1 for an id outside
 * 1 .. FC_BUS_MAX_ID. */
int fc_bus_port(const fc_bus *bus, fc_bus_class cls, int id);

/* Group address of a class (dotted quad into out, at least 16 bytes): the base's for
 * the control class and in single mode, else A.B.(id / 256).(id % 256). 0, or -1 (and
 * out empty) for an id outside 1 .. FC_BUS_MAX_ID. */
int fc_bus_group(const fc_bus *bus, fc_bus_class cls, int id, char *out, size_t outlen);

/* Full URL of a class, e.g. "udpm://239.255.76.67:7670?ttl=0". Returns 0, or -1
 * with a message (bad id, buffer too small). */
int fc_bus_url(const fc_bus *bus, fc_bus_class cls, int id, char *out, size_t outlen, char *err,
               size_t errlen);

/* The receive buffer the URL asks for (its recv_buf_size option, always present after
 * fc_bus_parse), in bytes; 0 if it is not a positive int. */
int fc_bus_recv_buf(const fc_bus *bus);

/* Channel name prefix + id, e.g. fc_bus_channel(buf, n, FC_CH_SENSORS, 3) = "FCS_SENSORS_3". */
void fc_bus_channel(char *out, size_t outlen, const char *prefix, int id);

/* True when two runs' port ranges intersect (they would hear each other). */
bool fc_bus_overlap(const fc_bus *a, const fc_bus *b);

#ifdef __cplusplus
}
#endif

#endif /* FC_BUS_H */
