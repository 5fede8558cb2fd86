// The filtered coefficients of a texel, from up to four RGBA32F targets. Samplers are read
// one by one: GLSL 3.30 cannot index an array of samplers with a loop variable.
uniform sampler2D uCoefficients0;
uniform sampler2D uCoefficients1;
uniform sampler2D uCoefficients2;
uniform sampler2D uCoefficients3;

void put(inout float v[4 * TARGETS], int t, vec4 c) {
    v[4 * t] = c.x; v[4 * t + 1] = c.y; v[4 * t + 2] = c.z; v[4 * t + 3] = c.w;
}

void coefficientsAt(vec2 uv, out float v[4 * TARGETS]) {
    put(v, 0, texture(uCoefficients0, uv));
#if TARGETS > 1
    put(v, 1, texture(uCoefficients1, uv));
#endif
#if TARGETS > 2
    put(v, 2, texture(uCoefficients2, uv));
#endif
#if TARGETS > 3
    put(v, 3, texture(uCoefficients3, uv));
#endif
}
