// Moment shadow mapping's reconstruction (B2; Peters & Klein 2015, Hamburger 4MSM). From four
// filtered moments b = (E[z], E[z²], E[z³], E[z⁴]), pulled towards (½, ½, ½, ½) by the moment
// bias α so the 3×3 Hankel matrix stays positive definite in float32:
//   1. solve [1 b1 b2; b1 b2 b3; b2 b3 b4] c = (1, z, z²) by Cholesky (LDLᵀ);
//   2. the roots z2 ≤ z3 of c3·x² + c2·x + c1 are the depths of the two other occluders of the
//      distribution with these moments that puts the most weight behind z;
//   3. the shadow intensity is the weight that distribution puts in front of z.
// Rust's techniques::msm::hamburger is the same, line for line, and is tested against it.
float msmShadowIntensity(vec4 moments, float z, float alpha) {
    vec4 b = mix(moments, vec4(0.5), alpha);
    // LDLᵀ of the Hankel matrix: d1 = 1, l21 = b1, l31 = b2.
    float d2 = b.y - b.x * b.x;
    float l32 = (b.z - b.x * b.y) / d2;
    float d3 = b.w - b.y * b.y - l32 * l32 * d2;
    // Forward, diagonal and back substitution.
    float y2 = (z - b.x) / d2;
    float y3 = (z * z - b.y - l32 * (z - b.x)) / d3;
    float c3 = y3;
    float c2 = y2 - l32 * c3;
    float c1 = 1.0 - b.x * c2 - b.y * c3;
    // The quadratic's roots.
    float p = c2 / c3;
    float q = c1 / c3;
    float r = sqrt(max(p * p * 0.25 - q, 0.0));
    float z2 = -0.5 * p - r;
    float z3 = -0.5 * p + r;
    float g;
    if (z <= z2) {
        g = 0.0;
    } else if (z <= z3) {
        g = (z * z3 - b.x * (z + z3) + b.y) / ((z3 - z2) * (z - z2));
    } else {
        g = 1.0 - (z2 * z3 - b.x * (z2 + z3) + b.y) / ((z - z2) * (z - z3));
    }
    return clamp(g, 0.0, 1.0);
}
