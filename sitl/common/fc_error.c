/* fc_error: see fc_error.h. */
#include "fc_error.h"

#include <stdarg.h>
#include <stdio.h>

int fc_fail(char *err, size_t errlen, const char *fmt, ...)
{
    if (err != NULL && errlen > 0u) {
        va_list ap;
        va_start(ap, fmt);
        (void)vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return -1;
}
