// ESM shadow pass (E2, E4): store exp(C·z0), z0 the fragment's linear light-space depth in
// [0, 1] (an orthographic projection keeps window depth linear), in a float colour target.
// LOG_SPACE stores C·z0 instead, the logarithm, for log-space filtering; DEPTH stores z0
// itself, to show what blurring a plain depth map does (F4).
uniform float uC;
out vec4 outValue;

void main() {
    float z0 = gl_FragCoord.z;
#if defined(LOG_SPACE)
    outValue = vec4(uC * z0);
#elif defined(DEPTH)
    outValue = vec4(z0);
#else
    outValue = vec4(exp(uC * z0));
#endif
}
