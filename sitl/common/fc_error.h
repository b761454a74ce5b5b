/* fc_error: the "write a message into the caller's buffer and fail" idiom of sitl/common. */
#ifndef FC_ERROR_H
#define FC_ERROR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* printf-formats into err (when err != NULL and errlen > 0) and returns -1. */
int fc_fail(char *err, size_t errlen, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif
