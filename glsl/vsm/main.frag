// VSM main pass (V4–V6, V9): Chebyshev's bound from the filtered moments.
#include "common/directional.glsl"
#include "vsm/chebyshev.glsl"

uniform sampler2D uMoments;
uniform float uMinVariance;
uniform float uBleedReduction;

void main() {
    vec3 p = shadowCoord();
    writeDirectional(p, chebyshevUpperBound(texture(uMoments, p.xy).xy, p.z, uMinVariance, uBleedReduction));
}
