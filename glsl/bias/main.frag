// Bias against acne (BEYOND.md B6): one nearest texel, fetched and compared here, with the
// receiver-side methods moving the comparison. METHOD (src/techniques/bias.rs, Method):
//   0 constant, 1 slope    the caster was pushed back in the shadow pass (glPolygonOffset):
//                          the receiver compares as it is;
//   2 normal offset        the lookup point moved along the normal (Holbert 2011);
//   3 receiver plane       the receiver's plane from dFdx/dFdy, at the texel's centre
//                          (Isidoro 2006);
//   4 adaptive             the receiver lifted above its potential false caster (Dou et al.
//                          2014).
#include "common/directional.glsl"
#include "common/receiver_plane.glsl"

uniform sampler2D uDepthMap;
uniform mat4 uLightViewProjectionInverse;
// World length of the normal offset (its texels times the texel's world size).
uniform float uNormalOffset;
// 1: the offset times sin(angle between normal and light); 0: the same at every angle.
uniform float uOffsetBySine;
// The receiver-side comparison's slack, in the map's [0, 1] depth.
uniform float uEpsilon;

// The centre of the texel that holds `uv`: where the shadow pass took the stored depth.
vec2 texelCentre(vec2 uv) {
    return (floor(uv * uShadowSize) + 0.5) / uShadowSize;
}

// A point of the map (xy in [0, 1], z its depth) back in the world.
vec3 worldOf(vec3 p) {
    vec4 w = uLightViewProjectionInverse * vec4(p * 2.0 - 1.0, 1.0);
    return w.xyz / w.w;
}

float lit(vec2 uv, float z) {
    return z <= texture(uDepthMap, uv).r ? 1.0 : 0.0;
}

void main() {
    vec3 n = viewFacingNormal();
    vec3 toLight = -uLightDir;
    // The matrix per pixel, not the interpolated shadowCoord(): the receiver-side methods
    // compare against the derivatives of p, and B6's ε was chosen (and its sweeps measured)
    // on these; the interpolated coordinate moves them (receiver plane, the grazing analytic
    // square: 1 → 22 pixels wrong).
    vec3 p = lightSpace(vWorldPos);
    float visibility;
#if METHOD == 2
    // Off the surface along its normal, k texels in world size (times sin θ): the receiver's
    // own texel then lies below the lookup point.
    float cosTheta = clamp(dot(n, toLight), 0.0, 1.0);
    float scale = mix(1.0, sqrt(1.0 - cosTheta * cosTheta), uOffsetBySine);
    vec3 moved = lightSpace(vWorldPos + n * uNormalOffset * scale);
    visibility = lit(moved.xy, moved.z - uEpsilon);
#elif METHOD == 3
    // The plane through the receiver, from the derivatives of its shadow coordinate, at the
    // point where the stored depth was taken.
    vec2 centre = texelCentre(p.xy);
    float zAtCentre = p.z + dot(receiverPlaneGradient(p), centre - p.xy);
    visibility = lit(p.xy, zAtCentre - uEpsilon);
#elif METHOD == 4
    // The light's ray through the texel's centre meets the receiver's tangent plane at the
    // potential false caster F; the receiver compares as if lifted just above F when F lies
    // nearer the light than the receiver (when F lies behind, nothing can shadow it falsely).
    // The tangent plane is the triangle's own (from the derivatives of the world position),
    // not the interpolated normal's: the map holds the triangle, and on a curved mesh the
    // smooth normal tilts away from it.
    vec3 facet = normalize(cross(dFdx(vWorldPos), dFdy(vWorldPos)));
    vec2 centre = texelCentre(p.xy);
    vec3 rayStart = worldOf(vec3(centre, 0.0));
    float along = dot(uLightDir, facet);
    // A plane the light grazes exactly meets the ray nowhere: the false caster goes to the
    // box's far side and the receiver keeps its own depth.
    float t = abs(along) > 1e-4 ? dot(vWorldPos - rayStart, facet) / along : 1e30;
    float zFalseCaster = lightSpace(rayStart + uLightDir * t).z;
    visibility = lit(p.xy, min(p.z, zFalseCaster) - uEpsilon);
#else
    visibility = lit(p.xy, p.z);
#endif
    writeDirectional(p, visibility);
}
