// Baked AO (A2): the single-channel texture baked on the CPU is the ambient light's
// multiplier; direct light unshadowed, as for SSAO.
#include "common/lighting.glsl"

in vec3 vAtlas;
uniform sampler2DArray uAo;
uniform vec3 uLightDir;

void main() {
    shadeWithAmbientOcclusion(viewFacingNormal(), -uLightDir, texture(uAo, vAtlas).r);
}
