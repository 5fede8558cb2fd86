// PSM, main pass (L1–L3): the fragment goes through the warped matrix — the light's
// projection in the camera's post-perspective space (PSM) or in LiSPSM's light-space
// perspective frustum, uniform = no warp — and is compared in hardware through a
// sampler2DShadow, as directional_shadows does with its orthographic box. The divide by w in
// shadowCoord() is what makes the map perspective; where the light sits behind the camera the
// map holds the greatest depth and the sampler's compare is flipped on the CPU side.
#include "common/directional.glsl"

uniform sampler2DShadow uShadowMap;

void main() {
    vec3 p = shadowCoord();
    writeDirectional(p, texture(uShadowMap, p));
}
