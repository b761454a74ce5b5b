/* Deliberately bad (gate self-test): newlib's reentrant heap entry point. */
#include <stddef.h>
struct _reent;
extern void *_malloc_r(struct _reent *r, size_t n);
void *bad_reent(struct _reent *r, size_t n);
void *bad_reent(struct _reent *r, size_t n) { return _malloc_r(r, n); }
