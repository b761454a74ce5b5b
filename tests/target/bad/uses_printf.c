/* Deliberately bad (gate self-test): I/O (an external symbol outside the allowed list). */
#include <stdio.h>
void bad_print(int x);
void bad_print(int x) { printf("%d\n", x); }
