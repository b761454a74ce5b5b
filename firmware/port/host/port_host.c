/*
 * port_host: fc_port.h for a POSIX host. The vector and the reference are read
 * (and the libm tape) from the files named by argv[1], argv[2] (and argv[3]); there is no instruction counter
 * and no stack painting (host instruction counts come from valgrind's callgrind,
 * see tests/target/bench_host.sh).
 */
#include <stdio.h>
#include <stdlib.h>

#include "fc_port.h"

void fc_port_init(void) {}

const char *fc_port_name(void)
{
#if defined(__x86_64__)
    return "host: x86-64, glibc libm";
#elif defined(__aarch64__)
    return "host: aarch64, glibc libm";
#else
    return "host";
#endif
}

static int slurp(const char *path, const uint8_t **data, size_t *len)
{
    FILE *f = fopen(path, "rb");
    long n;
    uint8_t *buf;
    if (f == NULL) {
        fprintf(stderr, "fcvec: cannot open %s\n", path);
        return -1;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return -1;
    }
    buf = malloc((size_t)n + 1u);
    if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "fcvec: cannot read %s\n", path);
        free(buf);
        fclose(f);
        return -1;
    }
    fclose(f);
    *data = buf;
    *len = (size_t)n;
    return 0;
}

int fc_port_vector(int argc, char **argv, const uint8_t **in, size_t *in_len,
                   const uint8_t **ref, size_t *ref_len, const uint8_t **tape,
                   size_t *tape_len)
{
    *tape = NULL;
    *tape_len = 0;
    if (argc != 3 && argc != 4) {
        fprintf(stderr, "usage: %s INPUT.bin REFERENCE.bin [TAPE.bin]\n",
                argc > 0 ? argv[0] : "replay");
        return -1;
    }
    if (slurp(argv[1], in, in_len) != 0 || slurp(argv[2], ref, ref_len) != 0) {
        return -1;
    }
    if (argc == 4 && slurp(argv[3], tape, tape_len) != 0) {
        return -1;
    }
    return 0;
}

uint32_t fc_port_insns_per_tick(void) { return 0u; }
uint32_t fc_port_ticks(void) { return 0u; }
uint32_t fc_port_ticks_between(uint32_t t0, uint32_t t1) { return t1 - t0; }
uint32_t fc_port_calibrate(uint32_t n_insns)
{
    (void)n_insns;
    return 0u;
}
uintptr_t fc_port_sp(void) { return 0u; }
uint32_t fc_port_stack_window(void) { return 0u; }
void fc_port_stack_paint(uintptr_t sp) { (void)sp; }
uint32_t fc_port_stack_used(uintptr_t sp)
{
    (void)sp;
    return 0u;
}
