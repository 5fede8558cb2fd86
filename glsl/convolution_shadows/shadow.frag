// Convolution shadow map, shadow pass (C1, C2): for k = 1..TERMS, sin(c_k·z0) and
// cos(c_k·z0), z0 the fragment's linear light-space depth, packed four to a target into
// TARGETS RGBA32F attachments written at once (glDrawBuffers): many components per texel.
#include "convolution_shadows/series.glsl"

layout(location = 0) out vec4 outCoefficients[TARGETS];

void main() {
    float z0 = gl_FragCoord.z;
    float v[4 * TARGETS];
    for (int i = 0; i < 4 * TARGETS; ++i) v[i] = 0.0;
    for (int k = 1; k <= TERMS; ++k) {
        float c = frequency(k);
        v[2 * k - 2] = sin(c * z0);
        v[2 * k - 1] = cos(c * z0);
    }
    for (int t = 0; t < TARGETS; ++t) {
        outCoefficients[t] = vec4(v[4 * t], v[4 * t + 1], v[4 * t + 2], v[4 * t + 3]);
    }
}
