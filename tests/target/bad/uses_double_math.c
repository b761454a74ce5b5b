/* Deliberately bad (gate self-test): double arithmetic, soft-float on an FPv4-SP core. */
float bad_mix(float a, double b);
float bad_mix(float a, double b) { return (float)((double)a * b + 1.0); }
