// Depth = distance to the light / one far for all six faces. Seamless linear filtering blends
// texels of neighbouring faces into one lookup; each face's perspective depth is measured
// along its own axis with its own near/far, so those texels disagree at every seam. Distance
// is the same whichever face stores it.
in vec3 vWorldPos;

uniform vec3 uLightPos;
uniform float uFar;
// glPolygonOffset does not apply to a depth the shader writes, so the same offset is added
// here: factor · the depth's slope across the pixel + units · the smallest depth step.
uniform float uBiasSlope;
uniform float uBiasConstant;

void main() {
    float depth = length(vWorldPos - uLightPos) / uFar;
    float slope = max(abs(dFdx(depth)), abs(dFdy(depth)));
    gl_FragDepth = clamp(depth + uBiasSlope * slope + uBiasConstant / 16777216.0, 0.0, 1.0);
}
