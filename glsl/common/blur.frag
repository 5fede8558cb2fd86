// One direction of a separable Gaussian blur (F7: filter the map before it is used): 2R+1
// taps along uDirection, read with texelFetch at texel centres so the source's sampling
// state does not matter, edges clamped. Run once across and once down.
// With LOG_SPACE the texels hold logarithms (ESM's log-space filtering): the weighted sum of
// exp(v) is formed relative to the largest tap, m + log(Σ w·exp(v − m)): every exp() is at
// most 1 and the sum at least the largest tap's weight, so nothing overflows or vanishes
// however large the exponents are.
// With ARRAY_SOURCE the source is layer uLayer of a 2D array (a cascade's map).
uniform ivec2 uDirection;
uniform float uWeights[RADIUS + 1];
out vec4 outValue;

#ifdef ARRAY_SOURCE
uniform sampler2DArray uSource;
uniform int uLayer;

vec4 tap(ivec2 p) {
    ivec2 size = textureSize(uSource, 0).xy;
    return texelFetch(uSource, ivec3(clamp(p, ivec2(0), size - 1), uLayer), 0);
}
#else
uniform sampler2D uSource;

vec4 tap(ivec2 p) {
    ivec2 size = textureSize(uSource, 0);
    return texelFetch(uSource, clamp(p, ivec2(0), size - 1), 0);
}
#endif

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 centre = tap(p);
#ifdef LOG_SPACE
    vec4 m = centre;
    for (int i = 1; i <= RADIUS; ++i) {
        m = max(m, max(tap(p + i * uDirection), tap(p - i * uDirection)));
    }
    vec4 sum = uWeights[0] * exp(centre - m);
    for (int i = 1; i <= RADIUS; ++i) {
        sum += uWeights[i] * (exp(tap(p + i * uDirection) - m) + exp(tap(p - i * uDirection) - m));
    }
    outValue = m + log(sum);
#else
    vec4 sum = uWeights[0] * centre;
    for (int i = 1; i <= RADIUS; ++i) {
        sum += uWeights[i] * (tap(p + i * uDirection) + tap(p - i * uDirection));
    }
    outValue = sum;
#endif
}
