// VSM shadow pass (V1, V3, V7): the first two moments of depth, z and z², z the fragment's
// linear light-space depth in [0, 1]. With MOMENT_BIAS the texel is taken as a small
// parallelogram whose depth varies linearly across it, with the gradient from dFdx/dFdy:
// the second moment of that depth is z² + ¼((∂z/∂x)² + (∂z/∂y)²) (equation 4), which
// widens the variance on slopes and removes almost all acne.
out vec4 outMoments;

void main() {
    float z = gl_FragCoord.z;
    float m2 = z * z;
#if MOMENT_BIAS
    float dx = dFdx(z);
    float dy = dFdy(z);
    m2 += 0.25 * (dx * dx + dy * dy);
#endif
    outMoments = vec4(z, m2, 0.0, 0.0);
}
