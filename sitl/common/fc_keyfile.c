/* fc_keyfile: the swarm's key file (fc_keyfile.h). */
#include "fc_keyfile.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* memset, then a compiler barrier that claims to read the memory: the stores cannot be
 * dropped as dead (the log chain wipes ~1 kB of temporaries per step; a volatile byte
 * loop cost 4.5 k instructions per step there). Elsewhere, the volatile byte loop. */
void fc_keyfile_wipe(void *p, size_t n)
{
#if defined(__GNUC__)
    memset(p, 0, n);
    __asm__ __volatile__("" : : "r"(p) : "memory");
#else
    volatile uint8_t *b = (volatile uint8_t *)p;
    size_t i;
    for (i = 0; i < n; ++i) b[i] = 0u;
#endif
}

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (err != NULL && errlen > 0) (void)vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

static int hex_digit(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

/* [b, e) without the spaces around it */
static void trim(const char **b, const char **e)
{
    while (*b < *e && is_space(**b)) ++*b;
    while (*e > *b && is_space((*e)[-1])) --*e;
}

static int span_is(const char *b, const char *e, const char *word)
{
    const size_t n = strlen(word);
    return (size_t)(e - b) == n && memcmp(b, word, n) == 0;
}

int fc_keyfile_load(const char *path, uint8_t master[FC_AUTH_KEY_BYTES], char *err, size_t errlen)
{
    static char text[FC_KEYFILE_MAX_BYTES + 1]; /* not on the stack: wiped below */
    size_t len, i;
    FILE *f;
    const char *p, *end;
    int line = 0, have_format = 0, have_master = 0, rc = 0;

    if (master == NULL || path == NULL) return fail(err, errlen, "key file: no path");
    fc_keyfile_wipe(master, FC_AUTH_KEY_BYTES);
    f = fopen(path, "rb");
    if (f == NULL) return fail(err, errlen, "%s: cannot open the key file: %s", path, strerror(errno));
    len = fread(text, 1, sizeof text, f);
    if (ferror(f)) {
        (void)fclose(f);
        fc_keyfile_wipe(text, sizeof text);
        return fail(err, errlen, "%s: cannot read the key file", path);
    }
    (void)fclose(f);
    if (len > FC_KEYFILE_MAX_BYTES) {
        fc_keyfile_wipe(text, sizeof text);
        return fail(err, errlen, "%s: larger than %d bytes: not a key file", path, FC_KEYFILE_MAX_BYTES);
    }
    text[len] = '\0';
    for (p = text, end = text + len; p < end && rc == 0;) {
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        const char *b = p, *e = eol != NULL ? eol : end, *eq, *kb, *ke, *vb, *ve;
        ++line;
        p = eol != NULL ? eol + 1 : end;
        if (memchr(b, '\0', (size_t)(e - b)) != NULL) {
            rc = fail(err, errlen, "%s:%d: a NUL byte: not a text key file", path, line);
            break;
        }
        trim(&b, &e);
        if (b == e || *b == '#') continue;
        eq = memchr(b, '=', (size_t)(e - b));
        if (eq == NULL) {
            rc = fail(err, errlen, "%s:%d: expected 'format = %s' or 'master = <64 hex digits>'", path, line,
                      FC_KEYFILE_FORMAT);
            break;
        }
        kb = b;
        ke = eq;
        vb = eq + 1;
        ve = e;
        trim(&kb, &ke);
        trim(&vb, &ve);
        if (span_is(kb, ke, "format")) {
            if (have_format) {
                rc = fail(err, errlen, "%s:%d: format given twice", path, line);
            } else if (!span_is(vb, ve, FC_KEYFILE_FORMAT)) {
                rc = fail(err, errlen, "%s:%d: format must be %s", path, line, FC_KEYFILE_FORMAT);
            }
            have_format = 1;
        } else if (span_is(kb, ke, "master")) {
            if (have_master) {
                rc = fail(err, errlen, "%s:%d: master given twice", path, line);
            } else if (ve - vb != 2 * FC_AUTH_KEY_BYTES) {
                rc = fail(err, errlen, "%s:%d: master must be %d hex digits (a %d-byte secret), got %d characters",
                          path, line, 2 * FC_AUTH_KEY_BYTES, FC_AUTH_KEY_BYTES, (int)(ve - vb));
            } else {
                for (i = 0; i < FC_AUTH_KEY_BYTES && rc == 0; ++i) {
                    const int hi = hex_digit(vb[2 * i]), lo = hex_digit(vb[2 * i + 1]);
                    if (hi < 0 || lo < 0) {
                        rc = fail(err, errlen, "%s:%d: master: character %d is not a hex digit", path, line,
                                  (int)(2 * i + (hi < 0 ? 1 : 2)));
                    } else {
                        master[i] = (uint8_t)(hi * 16 + lo);
                    }
                }
            }
            have_master = 1;
        } else {
            rc = fail(err, errlen, "%s:%d: unknown key (expected format or master)", path, line);
        }
    }
    fc_keyfile_wipe(text, sizeof text);
    if (rc == 0 && !have_format) rc = fail(err, errlen, "%s: no 'format = %s' line", path, FC_KEYFILE_FORMAT);
    if (rc == 0 && !have_master) rc = fail(err, errlen, "%s: no 'master = ...' line", path);
    if (rc == 0) {
        int any = 0;
        for (i = 0; i < FC_AUTH_KEY_BYTES; ++i) any |= master[i];
        if (!any) rc = fail(err, errlen, "%s: master is all zero: not a secret", path);
    }
    if (rc != 0) fc_keyfile_wipe(master, FC_AUTH_KEY_BYTES);
    return rc;
}
