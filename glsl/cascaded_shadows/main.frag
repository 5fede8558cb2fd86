// Cascaded shadow maps, main pass (L5, L6): pick the cascade by the fragment's view depth,
// read that cascade's map with the chosen filter (nearest, 2×2 PCF, ESM or VSM: the same
// shadow factors as the single-map techniques), and across the last BLEND_BAND of each
// cascade blend towards the next one so the change of resolution leaves no seam (L6).
#include "common/lighting.glsl"
#if defined(FILTER_ESM)
#include "esm/esm.glsl"
#elif defined(FILTER_VSM)
#include "vsm/chebyshev.glsl"
#endif

// The last cascade's light clip position, interpolated (common/scene.vert,
// uLightViewProjection set to that cascade's matrix: clip coordinates are linear in the world
// position, so interpolating them is exact in real numbers); cascade c's map coordinates are
// its scaled and offset per axis (the boxes share the light's axes), so no pixel multiplies a
// matrix. The last box is usually the largest, so covered pixels' coordinates stay near
// [0, 1]; cascade 0's, far outside its small box, lost float precision on a kilometre street.
in vec4 vLightClip;
uniform vec3 uCascadeScale[8];
uniform vec3 uCascadeOffset[8];
// View depths where the cascades start and end: uSplits[i] .. uSplits[i + 1].
uniform float uSplits[9];
uniform vec3 uLightDir;
uniform float uShadowSize;
uniform float uBlendBand;
uniform int uShowCascades;
uniform float uC;
uniform float uMinVariance;
uniform float uBleedReduction;
// KERNEL > 1: each cascade's texel in its depth range's units (world texel / box depth), for
// the slope bias of taps a texel and more from the pixel.
uniform float uTexelDepth[8];

// Every cascade is a layer of one 2D array texture, read through one sampler: the layer is
// the texture coordinate's third component, so picking cascade c is arithmetic, not a branch.
// Nearest (FILTER_NEAREST) reads each tap's depth and compares it here, as the compare with
// GL_NEAREST would: on llvmpipe a plain fetch costs a little less than its shadow sampler
// (the tutorial's 3x3 at 5 x 1024², one core: 40.1 → 39.1 ms); 2×2 PCF needs the hardware
// compare.
#if defined(FILTER_ESM) || defined(FILTER_VSM) || defined(FILTER_NEAREST)
uniform sampler2DArray uCascades;
#else
uniform sampler2DArrayShadow uCascades;
#endif

#if defined(FILTER_NEAREST)
float tap(vec2 xy, int c, float z) {
    return z <= texture(uCascades, vec3(xy, float(c))).r ? 1.0 : 0.0;
}
#elif !defined(FILTER_ESM) && !defined(FILTER_VSM)
float tap(vec2 xy, int c, float z) {
    return texture(uCascades, vec4(xy, float(c), z));
}
#endif

// `slope`: tan of the angle between the normal and the light (clamped), for KERNEL > 1.
float cascadeMap(int c, vec3 p, float slope) {
#if defined(FILTER_ESM)
    return esmVisibility(texture(uCascades, vec3(p.xy, float(c))).r, p.z, uC);
#elif defined(FILTER_VSM)
    return chebyshevUpperBound(texture(uCascades, vec3(p.xy, float(c))).xy, p.z, uMinVariance, uBleedReduction);
#else
    // F6's grid over the cascade, KERNEL × KERNEL compares a texel apart (1: one). A tap k
    // texels away lands on the receiver's own surface, nearer the light by up to k texels
    // times the slope: without a bias per pixel that grows with the slope (as the cascades
    // tutorial has, max(0.05 (1 - N·L), 0.005) scaled per cascade) the outer taps shadow a lit
    // face in a moiré. The farthest tap's reach, half a kernel and the texel itself.
#if KERNEL > 1
    p.z -= slope * uTexelDepth[c] * (float(KERNEL / 2) + 1.0);
#endif
    float sum = 0.0;
    for (int y = 0; y < KERNEL; ++y) {
        for (int x = 0; x < KERNEL; ++x) {
            vec2 offset = (vec2(x, y) - float(KERNEL / 2)) / uShadowSize;
            sum += tap(p.xy + offset, c, p.z);
        }
    }
    return sum / float(KERNEL * KERNEL);
#endif
}

// Within the map, or less than half a texel outside it: a box fitted tightly to what the
// camera sees (SDSM's partition) has its outermost pixels on its faces, and rounding put
// them in or out (the street looking down its length: a cascade's first row of pixels lit
// through the trees' shadows). Such a pixel is read at the edge (clampToMap).
bool inside(vec3 p) {
    float e = 0.5 / uShadowSize;
    return all(greaterThanEqual(p, vec3(-e))) && all(lessThanEqual(p, vec3(1.0 + e)));
}

vec3 clampToMap(vec3 p) {
    return clamp(p, 0.0, 1.0);
}

const vec3 CASCADE_TINT[8] = vec3[8](vec3(1.0, 0.45, 0.45), vec3(0.45, 1.0, 0.45), vec3(0.5, 0.6, 1.0), vec3(1.0, 1.0, 0.4),
                                     vec3(1.0, 0.5, 1.0), vec3(0.4, 1.0, 1.0), vec3(1.0, 0.75, 0.4), vec3(0.8, 0.8, 0.8));

void main() {
    // The view depth: a perspective camera's clip w, which the rasterizer hands over as
    // gl_FragCoord.w = 1 / w.
    float depth = 1.0 / gl_FragCoord.w;
    vec3 q = vLightClip.xyz / vLightClip.w * 0.5 + 0.5;
    // The cascade: how many splits lie at or before the pixel's depth, summed without a
    // branch (an if per cascade costs llvmpipe a masked store per variable per cascade).
    int c = 0;
    for (int i = 1; i < CASCADES; ++i) {
        c += int(depth >= uSplits[i]);
    }
    vec3 scale = uCascadeScale[c], offset = uCascadeOffset[c];
    float start = uSplits[c], end = uSplits[c + 1];
    vec3 p = q * scale + offset;
    bool covered = depth <= uSplits[CASCADES] && inside(p);
    vec3 n = viewFacingNormal();
    float cosine = clamp(dot(n, -uLightDir), 0.1, 1.0);
    float slope = sqrt(1.0 - cosine * cosine) / cosine;
    float visibility = covered ? cascadeMap(c, clampToMap(p), slope) : 1.0;
#if BLEND_BAND
    // L6: across the band before the split, fade into the next cascade. The next cascade is
    // looked up for every pixel and kept only inside the band, with no branch: llvmpipe runs
    // a branch's body for every group of pixels anyway (masked), so the loop run once or not
    // at all that stood here saved nothing (K = 8 main pass, interleaved runs: the same within
    // their spread), and a lookup outside control flow keeps its implicit derivatives defined
    // on any GPU. The second lookup is paid everywhere, so without a band it is not compiled.
    float band = uBlendBand * (end - start);
    int k = min(c + 1, CASCADES - 1);
    vec3 next = q * uCascadeScale[k] + uCascadeOffset[k];
    float nextVisibility = cascadeMap(k, clampToMap(next), slope);
    bool inBand = covered && c + 1 < CASCADES && band > 0.0 && depth > end - band && inside(next);
    visibility = inBand ? mix(nextVisibility, visibility, (end - depth) / band) : visibility;
#endif
    shadeAndWrite(n, -uLightDir, visibility);
    if (uShowCascades != 0) {
        outColor.rgb *= CASCADE_TINT[c];
    }
    writeAux(vec4(pixelsPerTexel(p.xy * uShadowSize), covered ? 1.0 : 0.0, float(c), 0.0));
}
