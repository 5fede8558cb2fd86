// Directional light, main pass (D1, F1): project the fragment with the light's orthographic
// view-projection and compare in hardware through a sampler2DShadow with nearest filtering,
// so the shadow map's texels stay visible (F1).
#include "common/directional.glsl"

uniform sampler2DShadow uShadowMap;

void main() {
    vec3 p = shadowCoord();
    writeDirectional(p, texture(uShadowMap, p));
}
