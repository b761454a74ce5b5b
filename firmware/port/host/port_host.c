/*
 * port_host: fc_port.h for a POSIX host. The vector and the reference are read
 * (and the libm tape) from the files named by argv[1], argv[2] (and argv[3]); there is no instruction counter
 * and no stack painting (host instruction counts come from valgrind's callgrind,
 * see tests/target/bench_host.sh). The files are mapped read-only, not copied: the
 * firmware tree uses no heap, its host glue included.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <sys/mman.h>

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
    void *map;
    if (f == NULL) {
        fprintf(stderr, "fcvec: cannot open %s\n", path);
        return -1;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) <= 0) {
        fprintf(stderr, "fcvec: cannot read %s (empty or not seekable)\n", path);
        fclose(f);
        return -1;
    }
    map = mmap(NULL, (size_t)n, PROT_READ, MAP_PRIVATE, fileno(f), 0);
    fclose(f); /* the mapping outlives the stream */
    if (map == MAP_FAILED) {
        fprintf(stderr, "fcvec: cannot map %s\n", path);
        return -1;
    }
    *data = (const uint8_t *)map;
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
