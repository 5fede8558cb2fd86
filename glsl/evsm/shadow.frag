// EVSM shadow pass (B1): the moments of both warps, (p, p², n, n²); EVSM2 keeps (p, p²) only.
// Filtered afterwards like VSM's moments (the shared prefilter).
#include "evsm/warp.glsl"

uniform float uCPos;
uniform float uCNeg;
out vec4 outMoments;

void main() {
    vec2 w = evsmWarp(gl_FragCoord.z, uCPos, uCNeg);
#if COMPONENTS == 4
    outMoments = vec4(w.x, w.x * w.x, w.y, w.y * w.y);
#else
    outMoments = vec4(w.x, w.x * w.x, 0.0, 0.0);
#endif
}
