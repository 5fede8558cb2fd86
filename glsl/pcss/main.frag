// Percentage-closer soft shadows, main pass (BEYOND.md B3; Fernando 2005). Three steps per
// pixel, for a light of finite size:
//   1. blocker search: the average depth of the map's texels nearer than the receiver, inside
//      the region of the map through which the receiver sees the light;
//   2. penumbra estimate: from similar triangles, the width of the light's footprint on the
//      blockers' plane, w = (d_receiver − d_blocker) · size / d_blocker (point light, a disk
//      of radius size) or (d_receiver − d_blocker) · tan θ (directional light, a cone of
//      angular radius θ);
//   3. PCF over that footprint: the fraction of taps that are not blocked.
// Both searches take a Poisson disk rotated per pixel (the noise trades banding for grain),
// and every tap is compared against the receiver's own plane at the tap, so a wide footprint
// does not shadow the receiver's own slope. POINT_LIGHT picks the cube map of a point light;
// otherwise the orthographic map of a directional one.
#ifdef POINT_LIGHT
#include "common/lighting.glsl"

uniform vec3 uLightPos;
// Distance to the light / uFar, in all six faces alike (point_shadows' --hardware-pcf map),
// read raw (no comparison): the blocker search needs the depths themselves.
uniform samplerCube uDistanceCube;
uniform float uFar;
// The light's disk radius, in scene units.
uniform float uLightSize;
// The nearest any geometry comes to the light: no blocker lies closer, which bounds the search.
uniform float uNearest;
// One texel of a face seen from the light, as a tangent: the footprint's smallest radius.
uniform float uTexelTan;
#else
#include "common/directional.glsl"
#include "common/receiver_plane.glsl"

uniform sampler2D uDepthMap;
// tan θ of the light's cone.
uniform float uLightTan;
// The fitted box's full extent: x and y across the map, z along the light (scene units).
uniform vec3 uBoxSize;
#if HIERARCHICAL
// glsl/pcss/chain.frag's planes: mip k - 2 holds level k (from 2), texels of 2^k map texels a side.
uniform sampler2D uChain;
uniform int uChainLevels;
#endif
#endif

uniform vec2 uBlockerDisk[MAX_SAMPLES];
uniform vec2 uFilterDisk[MAX_SAMPLES];
uniform int uBlockerSamples;
uniform int uFilterSamples;
// The cost measurement builds the steps apart: BLOCKER_SEARCH = 0 skips step 1 (a fixed
// footprint), FILTER = 0 skips step 3 (lit unless a blocker was found).
uniform float uFixedFootprint;

// Jimenez's interleaved gradient noise: a per-pixel rotation angle without a texture.
mat2 pixelRotation() {
    float a = 6.2831853 * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
    float c = cos(a), s = sin(a);
    return mat2(c, s, -s, c);
}

#ifdef POINT_LIGHT
// Distance from the light along the unit direction w to the receiver's plane (normal ng
// through the fragment): what a tap in direction w must be nearer than to block.
float planeDistance(vec3 w, vec3 r, vec3 ng) {
    float d = length(r);
    float c = dot(w, ng);
    if (abs(c) < 1e-4) return d;
    // Clamped: at silhouettes the derivatives span two surfaces.
    return clamp(dot(r, ng) / c, 0.5 * d, 2.0 * d);
}

float shadowFactor(vec3 r) {
    float dr = length(r);
    vec3 axis = r / dr;
    vec3 t = normalize(cross(axis, abs(axis.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0)));
    vec3 b = cross(axis, t);
    vec3 ng = normalize(cross(dFdx(vWorldPos), dFdy(vWorldPos)));
    mat2 rot = pixelRotation();
    float eps = 2e-3 * dr;

    // 1. Blocker search. A blocker at distance z from the light hides part of the light from
    // the receiver if it lies within R·(dr − z)/(dr·z) (a tangent) of the receiver's
    // direction; z ≥ uNearest bounds that region.
    float nearest = min(uNearest, 0.5 * dr);
    float searchTan = min(uLightSize * (dr - nearest) / (dr * nearest), 0.5);
    float footprintTan = uFixedFootprint;
#if BLOCKER_SEARCH
    float blockers = 0.0, count = 0.0;
    for (int i = 0; i < uBlockerSamples; ++i) {
        vec2 o = rot * uBlockerDisk[i] * searchTan;
        vec3 w = normalize(axis + o.x * t + o.y * b);
        float z = texture(uDistanceCube, w).r * uFar;
        if (z < planeDistance(w, r, ng) - eps) {
            blockers += z;
            count += 1.0;
        }
    }
    if (count == 0.0) return 1.0;
    float blocker = blockers / count;
    // 2. Penumbra: the light's footprint on the blockers' plane, as seen from the light.
    footprintTan = uLightSize * (dr - blocker) / (dr * blocker);
#endif
    footprintTan = max(footprintTan, uTexelTan);

#if !FILTER
    return footprintTan > 0.0 ? 1.0 : 0.0;
#endif
    // 3. PCF over the footprint.
    float lit = 0.0;
    for (int i = 0; i < uFilterSamples; ++i) {
        vec2 o = rot * uFilterDisk[i] * footprintTan;
        vec3 w = normalize(axis + o.x * t + o.y * b);
        lit += texture(uDistanceCube, w).r * uFar >= planeDistance(w, r, ng) - eps ? 1.0 : 0.0;
    }
    return lit / float(uFilterSamples);
}

void main() {
    vec3 r = vWorldPos - uLightPos;
    shadeAndWrite(viewFacingNormal(), normalize(-r), shadowFactor(r));
}
#else
#if HIERARCHICAL
// Whether no texel under the square p.xy ± search can block the receiver (the blocker test
// below, at any tap in the square): then the search would find nothing and the pixel is lit.
// The square is covered by at most 2 x 2 texels of the level whose texels are at least as
// wide; over each, the map lies no lower than its plane's least height above the receiver's
// plane (the gradients' difference times half the side) plus its rmin.
bool clearOfBlockers(vec3 p, vec2 gradient, vec2 search, float eps) {
    // A hair wider than the taps reach, so no rounding puts a tap past the square.
    vec2 reach = search * 1.001 + 1e-6;
    vec2 lo = p.xy - reach, hi = p.xy + reach;
    int k = max(2, int(ceil(log2(2.0 * max(reach.x, reach.y) * uShadowSize))));
    // Taps off the map read its edge texels, which lie elsewhere: not cleared.
    if (k > uChainLevels + 1 || any(lessThan(lo, vec2(0.0))) || any(greaterThan(hi, vec2(1.0)))) return false;
    float side = exp2(float(k)) / uShadowSize;
    ivec2 first = ivec2(floor(lo / side)), last = ivec2(floor(hi / side));
    bool clear = true;
    for (int i = 0; i < 4; ++i) {
        ivec2 t = min(first + ivec2(i & 1, i >> 1), last);
        vec4 plane = texelFetch(uChain, t, k - 2);
        vec2 centre = (vec2(t) + 0.5) * side;
        float above = plane.x - (p.z + dot(centre - p.xy, gradient)) - (abs(plane.y - gradient.x) + abs(plane.z - gradient.y)) * 0.5 * side + plane.w;
        // A margin for the rounding of the two sums (24-bit depths: 6e-8 a step).
        clear = clear && above >= 1e-6 - eps;
    }
    return clear;
}
#endif

float shadowFactor(vec3 p) {
    vec2 gradient = receiverPlaneGradient(p);
    mat2 rot = pixelRotation();
    const float eps = 2e-4;
    // Scene units to map units across the map.
    vec2 perUnit = 1.0 / uBoxSize.xy;

    // 1. Blocker search: a blocker hides part of the light if it lies within
    // (d_receiver − d_blocker)·tan θ of the receiver; the box's light side bounds the gap.
    vec2 search = p.z * uBoxSize.z * uLightTan * perUnit;
    vec2 footprint = vec2(uFixedFootprint) * perUnit;
#ifdef CLEARED_ONLY
    // The report's measure of the chain: lit exactly where it clears the pixel.
    return clearOfBlockers(p, gradient, search, eps) ? 1.0 : 0.0;
#endif
#if BLOCKER_SEARCH
    float blockers = 0.0, count = 0.0;
#if HIERARCHICAL
    // No taps where the chain shows the square clear: a loop, not an if, because llvmpipe
    // leaves a loop after one masked pass where a whole group of pixels has no taps left,
    // and runs an if's body everywhere.
    int taps = clearOfBlockers(p, gradient, search, eps) ? 0 : uBlockerSamples;
#else
    int taps = uBlockerSamples;
#endif
    for (int i = 0; i < taps; ++i) {
        vec2 o = rot * uBlockerDisk[i] * search;
        float z = texture(uDepthMap, p.xy + o).r;
        if (z < p.z + dot(o, gradient) - eps) {
            blockers += z;
            count += 1.0;
        }
    }
    if (count == 0.0) return 1.0;
    float blocker = blockers / count;
    // 2. Penumbra: the light's footprint on the blockers' plane.
    footprint = (p.z - blocker) * uBoxSize.z * uLightTan * perUnit;
#endif
    footprint = max(footprint, vec2(1.0 / uShadowSize));

#if !FILTER
    return footprint.x > 0.0 ? 1.0 : 0.0;
#endif
    // 3. PCF over the footprint.
    float lit = 0.0;
    for (int i = 0; i < uFilterSamples; ++i) {
        vec2 o = rot * uFilterDisk[i] * footprint;
        lit += texture(uDepthMap, p.xy + o).r >= p.z + dot(o, gradient) - eps ? 1.0 : 0.0;
    }
    return lit / float(uFilterSamples);
}

void main() {
    vec3 p = shadowCoord();
    writeDirectional(p, shadowFactor(p));
}
#endif
