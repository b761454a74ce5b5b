/* fc_bus: derivation of the per-class LCM URLs from the base URL (fc_bus.h). */
#include "fc_bus.h"

#include <limits.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fc_error.h"

#define fail fc_fail /* fc_error.h */

/* Dotted quad a.b.c.d, each 0..255, nothing else; octets into o. */
static int parse_quad(const char *s, size_t n, int o[4])
{
    size_t i = 0u;
    int k;
    for (k = 0; k < 4; ++k) {
        int v = 0, digits = 0;
        while (i < n && s[i] >= '0' && s[i] <= '9' && digits < 4) {
            v = v * 10 + (s[i] - '0');
            ++i;
            ++digits;
        }
        if (digits == 0 || digits > 3 || v > 255) {
            return -1;
        }
        o[k] = v;
        if (k < 3) {
            if (i >= n || s[i] != '.') {
                return -1;
            }
            ++i;
        }
    }
    return i == n ? 0 : -1;
}

int fc_bus_parse(const char *url, fc_bus *bus, char *err, size_t errlen)
{
    static const char scheme[] = "udpm://";
    const char *host, *colon, *portstr, *end;
    char *stop = NULL;
    long port;
    int o[4];
    size_t hostlen, optlen;

    if (url == NULL || bus == NULL) {
        return fail(err, errlen, "bus URL: none given");
    }
    memset(bus, 0, sizeof *bus);
    if (strncmp(url, scheme, sizeof scheme - 1u) != 0) {
        return fail(err, errlen, "bus URL '%s': expected udpm://GROUP:PORT[?options]", url);
    }
    host = url + sizeof scheme - 1u;
    colon = strchr(host, ':');
    if (colon == NULL) {
        return fail(err, errlen, "bus URL '%s': no port (expected udpm://GROUP:PORT[?options])", url);
    }
    hostlen = (size_t)(colon - host);
    if (parse_quad(host, hostlen, o) != 0) {
        return fail(err, errlen, "bus URL '%s': '%.*s' is not a dotted-quad IPv4 address", url,
                    (int)hostlen, host);
    }
    if (o[0] < 224 || o[0] > 239) {
        return fail(err, errlen,
                    "bus URL '%s': %.*s is not a multicast group (224.0.0.0 .. 239.255.255.255)", url,
                    (int)hostlen, host);
    }
    if (o[0] == 224 && o[1] == 0) {
        return fail(err, errlen,
                    "bus URL '%s': the UAVs' groups would be in 224.0.0.0/16, whose 224.0.0.0/24 is "
                    "link-local control traffic; use e.g. 239.255.%d.%d",
                    url, o[2], o[3]);
    }
    portstr = colon + 1;
    if (*portstr < '0' || *portstr > '9') {
        return fail(err, errlen, "bus URL '%s': port is not a number", url);
    }
    port = strtol(portstr, &stop, 10);
    end = stop;
    if (*end != '\0' && *end != '?') {
        return fail(err, errlen, "bus URL '%s': unexpected '%s' after the port", url, end);
    }
    if (port < 1 || port > 65535 - (FC_BUS_SPAN - 1)) {
        return fail(err, errlen,
                    "bus URL '%s': port %ld out of range: a run uses PORT .. PORT + %d, so PORT "
                    "must be in 1 .. %d",
                    url, port, FC_BUS_SPAN - 1, 65535 - (FC_BUS_SPAN - 1));
    }
    optlen = strlen(end);
    if (optlen >= sizeof bus->options - 40u) {
        return fail(err, errlen, "bus URL '%s': options longer than %u characters", url,
                    (unsigned)(sizeof bus->options - 41u));
    }
    (void)snprintf(bus->addr, sizeof bus->addr, "%d.%d.%d.%d", o[0], o[1], o[2], o[3]);
    bus->port = (int)port;
    memcpy(bus->options, end, optlen + 1u);
    if (strstr(end, "recv_buf_size=") == NULL) {
        (void)snprintf(bus->options + optlen, sizeof bus->options - optlen, "%srecv_buf_size=%d",
                       optlen > 1u ? "&" : (optlen == 1u ? "" : "?"), FC_BUS_RECV_BUF);
    }
    bus->single = false;
    return 0;
}

int fc_bus_port(const fc_bus *bus, fc_bus_class cls, int id)
{
    if (cls != FC_BUS_CONTROL && (id < 1 || id > FC_BUS_MAX_ID)) {
        return -1;
    }
    if (bus->single) {
        return bus->port;
    }
    switch (cls) {
    case FC_BUS_CONTROL:
        return bus->port;
    case FC_BUS_INBOUND:
        return bus->port + FC_BUS_INBOUND_PORT;
    case FC_BUS_NEIGHBOUR:
        return bus->port + FC_BUS_NEIGHBOUR_PORT;
    default:
        return -1;
    }
}

int fc_bus_group(const fc_bus *bus, fc_bus_class cls, int id, char *out, size_t outlen)
{
    int a = 0, b = 0;
    if (outlen > 0) {
        out[0] = '\0';
    }
    if (fc_bus_port(bus, cls, id) < 0 || outlen < 16) {
        return -1;
    }
    if (bus->single || cls == FC_BUS_CONTROL) {
        (void)snprintf(out, outlen, "%s", bus->addr);
        return 0;
    }
    if (sscanf(bus->addr, "%d.%d.", &a, &b) != 2) {
        return -1;
    }
    (void)snprintf(out, outlen, "%d.%d.%d.%d", a, b, id / 256, id % 256);
    return 0;
}

int fc_bus_url(const fc_bus *bus, fc_bus_class cls, int id, char *out, size_t outlen, char *err,
               size_t errlen)
{
    int port = fc_bus_port(bus, cls, id);
    char group[16];
    int n;
    if (port < 0 || fc_bus_group(bus, cls, id, group, sizeof group) != 0) {
        return fail(err, errlen, "UAV id %d cannot be on the bus: ids must be 1 .. %d", id,
                    FC_BUS_MAX_ID);
    }
    n = snprintf(out, outlen, "udpm://%s:%d%s", group, port, bus->options);
    if (n < 0 || (size_t)n >= outlen) {
        return fail(err, errlen, "bus URL longer than %u characters", (unsigned)outlen);
    }
    return 0;
}

int fc_bus_recv_buf(const fc_bus *bus)
{
    const char *v = strstr(bus->options, "recv_buf_size=");
    long n = 0;
    if (v == NULL) {
        return 0;
    }
    for (v += strlen("recv_buf_size="); *v >= '0' && *v <= '9' && n <= INT_MAX / 10; ++v) {
        n = n * 10 + (*v - '0');
    }
    return n > 0 && n <= INT_MAX && (*v == '\0' || *v == '&') ? (int)n : 0;
}

void fc_bus_channel(char *out, size_t outlen, const char *prefix, int id)
{
    (void)snprintf(out, outlen, "%s%d", prefix, id);
}

bool fc_bus_overlap(const fc_bus *a, const fc_bus *b)
{
    return abs(a->port - b->port) < FC_BUS_SPAN;
}
