// Test shader: fragment i of a row reconstructs the shadow intensity of the moments uMoments
// at receiver depth uDepths[i], through the same GLSL the main pass uses.
#include "msm/hamburger.glsl"

uniform vec4 uMoments;
uniform float uDepths[64];
uniform float uAlpha;
out vec4 outValue;

void main() {
    outValue = vec4(msmShadowIntensity(uMoments, uDepths[int(gl_FragCoord.x)], uAlpha), 0.0, 0.0, 1.0);
}
