/* Deliberately bad (gate self-test): a double libm entry point (sqrt, not sqrtf). */
#include <math.h>
float bad_root(float x);
float bad_root(float x) { return (float)sqrt((double)x); }
