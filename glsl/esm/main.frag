// ESM main pass (E1, E3): F(z) = min(1, exp(-C·z) · stored), z the receiver's light-space
// depth: a result above 1 (receiver in front of the occluder) is lit. The map may have been
// blurred and mipmapped first (F7): its values interpolate meaningfully.
#include "common/directional.glsl"
#include "esm/esm.glsl"

uniform sampler2D uMap;
uniform float uC;

// A plain depth map compared against (F4) needs the usual bias against acne.
const float DEPTH_BIAS = 0.0015;

void main() {
    vec3 p = shadowCoord();
    float stored = texture(uMap, p.xy).r;
#if defined(LOG_SPACE)
    float visibility = esmVisibilityLog(stored, p.z, uC);
#elif defined(DEPTH)
    float visibility = p.z - DEPTH_BIAS <= stored ? 1.0 : 0.0;
#else
    float visibility = esmVisibility(stored, p.z, uC);
#endif
    writeDirectional(p, visibility);
}
