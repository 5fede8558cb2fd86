// A directional light's orthographic shadow map, as every single-map technique reads it:
// the fragment in the map's coordinates, whether the fitted box covers it, and the shared
// shading with the effective-resolution measure of D3 in outAux (the analysis build's).
#include "common/lighting.glsl"

uniform mat4 uLightViewProjection;
// The direction light travels (from the light into the scene).
uniform vec3 uLightDir;
uniform float uShadowSize;

// The fragment's position in the light's clip space, from the vertex shader: clip
// coordinates are linear in the world position, so interpolating them is exact, and a
// pixel only divides (for PSM's perspective) where multiplying by the matrix per pixel cost
// a sixth of a lean pass (pcf 3x3 at 1280x720, one core: 22.9 → 18.9 ms).
in vec4 vLightClip;

// Shadow-map coordinates: xy in [0, 1] across the map, z the light-space depth in [0, 1]
// (0 at the light's side of the box).
vec3 toMap(vec4 clip) {
    return clip.xyz / clip.w * 0.5 + 0.5;
}

// The fragment's own shadow-map coordinates.
vec3 shadowCoord() {
    return toMap(vLightClip);
}

// Any other world point's (a point moved off the surface, along a ray).
vec3 lightSpace(vec3 world) {
    return toMap(uLightViewProjection * vec4(world, 1.0));
}

// Outside the fitted box nothing was rendered into the map.
bool insideMap(vec3 p) {
    return all(greaterThanEqual(p, vec3(0.0))) && all(lessThanEqual(p, vec3(1.0)));
}

// Shades with `visibility` (1 outside the map: not covered means not shadowed) and records
// the texel density and coverage.
void writeDirectional(vec3 p, float visibility) {
    bool covered = insideMap(p);
    shadeAndWrite(viewFacingNormal(), -uLightDir, covered ? visibility : 1.0);
    writeAux(vec4(pixelsPerTexel(p.xy * uShadowSize), covered ? 1.0 : 0.0, 0.0, 0.0));
}
