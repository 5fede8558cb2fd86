// SSAO composite (A2, A3): the ambient term times the AO buffer, plus unshadowed direct light.
#include "common/lighting.glsl"

uniform sampler2D uAo;
uniform vec2 uViewport;
uniform vec3 uLightDir;

void main() {
    float ao = texture(uAo, gl_FragCoord.xy / uViewport).r;
    shadeWithAmbientOcclusion(viewFacingNormal(), -uLightDir, ao);
}
