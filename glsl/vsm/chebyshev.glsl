// VSM's shadow factor (V4–V6, V9): from the (filtered) moments, μ = E[z] and
// σ² = E[z²] − μ² (equation 2); a receiver at depth z ≤ μ is lit, beyond it the one-sided
// Chebyshev (Cantelli) bound σ² / (σ² + (z − μ)²) (equation 3) is an upper bound of the lit
// fraction. Light bleeding (V9): the bound stays well above 0 where σ² is large (distant
// occluders in one texel); linstep(A, 1, p) treats p below A as shadow and stretches the rest.

float linstep(float lo, float hi, float v) {
    return clamp((v - lo) / (hi - lo), 0.0, 1.0);
}

// minVariance keeps σ² positive where float rounding makes E[z²] < μ².
float chebyshevUpperBound(vec2 moments, float z, float minVariance, float bleedReduction) {
    float mu = moments.x;
    if (z <= mu) return 1.0;
    float variance = max(moments.y - mu * mu, minVariance);
    float d = z - mu;
    float p = variance / (variance + d * d);
    return linstep(bleedReduction, 1.0, p);
}
