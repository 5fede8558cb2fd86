// EVSM's warps (B1): the light-space depth z in [0, 1], mapped to [-1, 1], through a positive
// exponential p = exp(c+ z) and a negative one n = -exp(-c- z). Both grow with z, so
// Chebyshev's bound applies to each as it does to z itself (VSM), and the steep warps make the
// variance of distant occluders tiny relative to the receiver's distance: less bleeding.
vec2 evsmWarp(float depth, float cPos, float cNeg) {
    float z = 2.0 * depth - 1.0;
    return vec2(exp(cPos * z), -exp(-cNeg * z));
}
