// The Fourier series of the shadow test (Annen et al. 2007). The step H(z0 − z), 1 where the
// receiver at z lies in front of the occluder at z0, is on (−1, 1) the square wave
//     H(d) = 1/2 + 2 Σ_k sin(c_k·d) / c_k,   c_k = π(2k − 1),   d = z0 − z,
// and sin(c_k(z0 − z)) = sin(c_k z0)·cos(c_k z) − cos(c_k z0)·sin(c_k z): linear in the
// coefficients sin(c_k z0), cos(c_k z0) a texel stores (C1), so they filter (C2).
// Truncated at TERMS terms it rings near the step (Gibbs); the remedies of the paper are a
// damping of the higher terms, exp(−A·(k/M)²), and a scale/offset of the reconstruction.

const float PI = 3.14159265358979;

float frequency(int k) {
    return PI * float(2 * k - 1);
}

// v holds sin(c_1 z0), cos(c_1 z0), sin(c_2 z0), ... (filtered); z the receiver's depth.
float reconstruct(float v[4 * TARGETS], float z, float attenuation, float offset, float scale) {
    float zr = z - offset;
    float sum = 0.5;
    for (int k = 1; k <= TERMS; ++k) {
        float c = frequency(k);
        float w = exp(-attenuation * pow(float(k) / float(TERMS), 2.0));
        sum += 2.0 * w / c * (v[2 * k - 2] * cos(c * zr) - v[2 * k - 1] * sin(c * zr));
    }
    return clamp(scale * (sum - 0.5) + 0.5, 0.0, 1.0);
}
