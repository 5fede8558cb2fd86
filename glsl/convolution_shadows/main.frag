// Convolution shadow map, main pass: the filtered coefficients at the fragment's texel,
// the truncated series evaluated at the receiver's depth, clamped to [0, 1].
#include "common/directional.glsl"
#include "convolution_shadows/series.glsl"
#include "convolution_shadows/coefficients.glsl"

uniform float uAttenuation;
uniform float uOffset;
uniform float uScale;

void main() {
    vec3 p = shadowCoord();
    float v[4 * TARGETS];
    coefficientsAt(p.xy, v);
    writeDirectional(p, reconstruct(v, p.z, uAttenuation, uOffset, uScale));
}
