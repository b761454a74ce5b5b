/* Deliberately bad (gate self-test): the heap. */
#include <stdlib.h>
float *bad_alloc(unsigned n);
float *bad_alloc(unsigned n) { return malloc(n * sizeof(float)); }
