// Directional light, main pass (D1, F1): project the fragment with the light's orthographic
// view-projection and compare in hardware through a sampler2DShadow with nearest filtering,
// so the shadow map's texels stay visible (F1).
#include "common/lighting.glsl"

uniform mat4 uLightViewProjection;
uniform sampler2DShadow uShadowMap;
// The direction light travels (from the light into the scene).
uniform vec3 uLightDir;
uniform float uShadowSize;

void main() {
    vec3 n = viewFacingNormal();
    vec4 clip = uLightViewProjection * vec4(vWorldPos, 1.0);
    vec3 p = clip.xyz / clip.w * 0.5 + 0.5;
    // Outside the fitted box nothing was rendered: count it as lit, and say so in outAux.
    bool covered = all(greaterThanEqual(p, vec3(0.0))) && all(lessThanEqual(p, vec3(1.0)));
    float visibility = covered ? texture(uShadowMap, p) : 1.0;
    shadeAndWrite(n, -uLightDir, visibility);
    outAux = vec4(pixelsPerTexel(p.xy * uShadowSize), covered ? 1.0 : 0.0, 0.0, 0.0);
}
