// Point light, main pass (P4, P6): look up the cube shadow map in the direction from the light
// to the fragment and compare against the depth this fragment would have had in the face GL
// picks for that direction.
#include "common/lighting.glsl"

uniform vec3 uLightPos;
uniform samplerCubeShadow uShadowCube;
// Each face's own near and far (P6): the faces are fitted separately.
uniform vec2 uFaceNearFar[6];
// The far all faces share when they store distances (DISTANCE, with --hardware-pcf).
uniform float uFar;

// The face GL's cube-map table picks (the major axis of r), and |ma|.
int majorAxisFace(vec3 r, out float ma) {
    vec3 a = abs(r);
    if (a.x >= a.y && a.x >= a.z) { ma = a.x; return r.x > 0.0 ? 0 : 1; }
    if (a.y >= a.z)               { ma = a.y; return r.y > 0.0 ? 2 : 3; }
    ma = a.z;                       return r.z > 0.0 ? 4 : 5;
}

// Window-space depth of a point at distance ma along the face's axis, through that face's
// perspective projection (projection::cube::face_depth is the same on the CPU).
float faceDepth(vec2 nf, float ma) {
    float n = nf.x, f = nf.y;
    float ndc = (f + n) / (f - n) - 2.0 * f * n / ((f - n) * ma);
    return ndc * 0.5 + 0.5;
}

void main() {
    vec3 n = viewFacingNormal();
    vec3 r = vWorldPos - uLightPos;
    float ma;
    int face = majorAxisFace(r, ma);
#ifdef DISTANCE
    // --hardware-pcf: every face stores the distance to the light over one far.
    float reference = length(r) / uFar;
#else
    float reference = faceDepth(uFaceNearFar[face], ma);
#endif
    // samplerCubeShadow: 1 where reference <= stored depth (GL_LEQUAL), i.e. lit.
    float visibility = texture(uShadowCube, vec4(r, reference));
    shadeAndWrite(n, normalize(-r), visibility);
}
