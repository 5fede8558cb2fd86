// Test shader: fragment i of a row evaluates the series at texel uTexel with receiver depth
// uDepths[i], through the same GLSL the main pass uses.
#include "convolution_shadows/series.glsl"
#include "convolution_shadows/coefficients.glsl"

uniform vec2 uTexelCentre;
uniform float uDepths[64];
uniform float uAttenuation;
uniform float uOffset;
uniform float uScale;
out vec4 outValue;

void main() {
    float v[4 * TARGETS];
    coefficientsAt(uTexelCentre, v);
    outValue = vec4(reconstruct(v, uDepths[int(gl_FragCoord.x)], uAttenuation, uOffset, uScale), 0.0, 0.0, 1.0);
}
