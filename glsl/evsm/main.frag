// EVSM main pass (B1): Chebyshev's bound (VSM's, V5) on each warp of the receiver's depth;
// EVSM4 takes the smaller of the two. The variance floor is the VSM one scaled by the warp's
// slope at the receiver (dw/dz = 2c·w), so it means the same depth spread in both spaces.
#include "common/directional.glsl"
#include "vsm/chebyshev.glsl"
#include "evsm/warp.glsl"

uniform sampler2D uMoments;
uniform float uCPos;
uniform float uCNeg;
uniform float uMinVariance;
uniform float uBleedReduction;

float warpedBound(vec2 moments, float w, float c) {
    float slope = 2.0 * c * w;
    return chebyshevUpperBound(moments, w, uMinVariance * slope * slope, uBleedReduction);
}

void main() {
    vec3 p = shadowCoord();
    vec4 m = texture(uMoments, p.xy);
    vec2 w = evsmWarp(p.z, uCPos, uCNeg);
    float visibility = warpedBound(m.xy, w.x, uCPos);
#if COMPONENTS == 4
    visibility = min(visibility, warpedBound(m.zw, w.y, uCNeg));
#endif
    writeDirectional(p, visibility);
}
