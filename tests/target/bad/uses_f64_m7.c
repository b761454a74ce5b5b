/* Deliberately bad (gate self-test): on the double-precision FPv5 of the M7 a double is
 * hardware f64 code, with no helper call for nm to see; the objdump check must see it. */
float bad_hw_double(float a, float b);
float bad_hw_double(float a, float b) { return (float)((double)a * 1.1 + (double)b); }
