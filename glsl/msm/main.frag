// MSM main pass (B2): the Hamburger 4MSM reconstruction of the filtered moments at the
// receiver's light-space depth; lit = 1 − the shadow intensity.
#include "common/directional.glsl"
#include "msm/hamburger.glsl"
#ifdef QUANTIZE
#include "msm/quantize.glsl"
#endif

uniform sampler2D uMoments;
uniform float uAlpha;

void main() {
    vec3 p = shadowCoord();
    vec4 moments = texture(uMoments, p.xy);
#ifdef QUANTIZE
    moments = dequantizeMoments(moments);
#endif
    writeDirectional(p, 1.0 - msmShadowIntensity(moments, p.z, uAlpha));
}
