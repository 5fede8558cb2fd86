// Filtering the shadow test (F3–F6). One of four filters, chosen by a #define:
//   FILTER_NEAREST       one hardware compare of the nearest texel: the staircase of F1;
//   FILTER_LINEAR_DEPTH  the depth map itself filtered (bilinear, or trilinear with mipmaps)
//                        as a plain sampler2D, then compared: the pointless filtering of F4;
//   FILTER_HARDWARE      sampler2DShadow with GL_LINEAR: four compares, bilinearly blended (F5);
//   FILTER_GRID          N×N taps in this shader (F6), KERNEL_RADIUS = (N - 1) / 2, each tap a
//                        hardware 2×2 compare or (TAPS_NEAREST) one texel fetched and compared.
#include "common/directional.glsl"

#ifdef FILTER_LINEAR_DEPTH
uniform sampler2D uDepthMap;

float shadowFactor(vec3 p) {
    // Interpolated depth, compared once: the result is still 0 or 1, only the boundary moves.
    return p.z <= texture(uDepthMap, p.xy).r ? 1.0 : 0.0;
}
#else
#if defined(FILTER_GRID) && TAPS_NEAREST
// A nearest tap compares one texel: fetched and compared here, as a compare with GL_NEAREST
// would (on llvmpipe a plain fetch costs less than its shadow sampler: about 6 of the 40 ms
// of a 3×3 main pass at 1280x720, on one core).
uniform sampler2D uShadowMap;

float tap(vec3 p) {
    return p.z <= texture(uShadowMap, p.xy).r ? 1.0 : 0.0;
}
#else
uniform sampler2DShadow uShadowMap;

float tap(vec3 p) {
    return texture(uShadowMap, p);
}
#endif

#ifdef FILTER_GRID
#include "common/receiver_plane.glsl"

// PLANE_BIAS = 0 turns the receiver-plane bias off and shows the acne it prevents.
vec2 depthGradient(vec3 p) {
    return receiverPlaneGradient(p) * PLANE_BIAS;
}

float shadowFactor(vec3 p) {
    vec2 texel = vec2(1.0 / uShadowSize);
    vec2 gradient = depthGradient(p);
    float sum = 0.0;
    // O(N²) taps for every pixel: not separable, because each tap compares before averaging.
    for (int j = -KERNEL_RADIUS; j <= KERNEL_RADIUS; ++j) {
        for (int i = -KERNEL_RADIUS; i <= KERNEL_RADIUS; ++i) {
            vec2 offset = vec2(i, j) * texel;
            sum += tap(vec3(p.xy + offset, p.z + dot(offset, gradient)));
        }
    }
    float n = float(2 * KERNEL_RADIUS + 1);
    return sum / (n * n);
}
#else
float shadowFactor(vec3 p) {
    return tap(p);
}
#endif
#endif

void main() {
    vec3 p = shadowCoord();
    writeDirectional(p, shadowFactor(p));
}
