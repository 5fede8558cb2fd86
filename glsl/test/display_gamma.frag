// Test shader: fragment i of a row of uWidth writes the lit images' display gamma of
// i / (uWidth - 1), through the same GLSL the main passes use.
#include "common/lighting.glsl"

uniform float uWidth;

void main() {
    float x = (gl_FragCoord.x - 0.5) / (uWidth - 1.0);
    outColor = vec4(displayGamma(vec3(x)), 1.0);
}
