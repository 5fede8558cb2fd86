// The shared main pass: Blinn-Phong with an ambient term, the direct part multiplied by the
// technique's shadow factor. Every main-pass shader is built twice (techniques::MainProgram):
// lean, writing the lit colour only, as an application would — the timed frame — and with
// ANALYSIS defined, also writing what the report and the ground truth read back: the shadow
// factor itself, the world normal, and `outAux`, the technique's per-pixel measures (r:
// screen pixels per shadow-map texel, the effective resolution of D3, 0 where not measured;
// g: 1 where the receiver lies inside the shadow map). shadeAndWrite sets outAux to "not
// measured, covered"; a technique overwrites it through writeAux.

in vec3 vWorldPos;
in vec3 vNormal;
in vec3 vAlbedo;

uniform vec3 uEyePos;

layout(location = 0) out vec4 outColor;
#ifdef ANALYSIS
layout(location = 1) out vec4 outVisibility;
layout(location = 2) out vec4 outNormal;
layout(location = 3) out vec4 outAux;
#endif

// The analysis outputs; in the lean build nothing, and the compiler drops what fed them.
void writeAnalysis(float visibility, vec3 n) {
#ifdef ANALYSIS
    outVisibility = vec4(visibility, visibility, visibility, 1.0);
    outNormal = vec4(n, 1.0);
    outAux = vec4(0.0, 1.0, 0.0, 0.0);
#endif
}

void writeAux(vec4 aux) {
#ifdef ANALYSIS
    outAux = aux;
#endif
}

const vec3 LIGHT_COLOR = vec3(1.0, 0.96, 0.9);
const float AMBIENT = 0.22;
const float SPECULAR = 0.25;

// The highlight's x^48 (Blinn-Phong's shininess) by squaring, x^16 cubed: exact, where pow
// would be exp2(48·log2 x), two polynomial approximations a pixel on llvmpipe (measured: 24.2
// → 23.0 ms of a lean 1280x720 main pass, one core).
float shininess48(float x) {
    float x2 = x * x, x4 = x2 * x2, x8 = x4 * x4, x16 = x8 * x8;
    return x16 * x16 * x16;
}

// The display gamma x^(1/2.2), for x in [0, 1], as t·P(t) with t = x^(1/4), two square roots:
// pow is exp2(log2(x) / 2.2), two polynomial approximations a channel on llvmpipe, where a
// square root is one instruction. P's coefficients: a least-squares fit reweighted towards its
// largest error, their sum held at 1 so that white stays white; within 0.05 of an 8-bit step
// of pow (tests/golden.rs), so a lit pixel moves by one step at most and few do.
vec3 displayGamma(vec3 x) {
    vec3 t = sqrt(sqrt(x));
    return t * (0.0233763 + t * (1.3508837 + t * (-0.7708280 + t * (0.5842501 + t * -0.1876821))));
}

// The normal facing the viewer: OBJ files wind both ways, and a thin plate is seen from
// either side.
vec3 viewFacingNormal() {
    vec3 n = normalize(vNormal);
    return dot(n, uEyePos - vWorldPos) < 0.0 ? -n : n;
}

// toLight: unit vector from the surface towards the light.
void shadeAndWrite(vec3 n, vec3 toLight, float visibility) {
    vec3 v = normalize(uEyePos - vWorldPos);
    vec3 h = normalize(toLight + v);
    float diffuse = max(dot(n, toLight), 0.0);
    float specular = diffuse > 0.0 ? SPECULAR * shininess48(max(dot(n, h), 0.0)) : 0.0;
    vec3 direct = (vAlbedo * diffuse + vec3(specular)) * LIGHT_COLOR * visibility;
    vec3 color = vAlbedo * AMBIENT + direct;
    outColor = vec4(displayGamma(clamp(color, 0.0, 1.0)), 1.0);
    writeAnalysis(visibility, n);
}

// Ambient occlusion's composite (A2): the ambient term, made stronger so AO shows, times
// `ao`; direct light unshadowed. The analysis build's outVisibility holds the AO term.
const float AMBIENT_FOR_AO = 0.55;

void shadeWithAmbientOcclusion(vec3 n, vec3 toLight, float ao) {
    float diffuse = max(dot(n, toLight), 0.0);
    vec3 color = vAlbedo * AMBIENT_FOR_AO * ao + vAlbedo * diffuse * LIGHT_COLOR * 0.6;
    outColor = vec4(displayGamma(clamp(color, 0.0, 1.0)), 1.0);
    writeAnalysis(ao, n);
}

// D3's effective resolution: screen pixels covered by one shadow-map texel, from the
// screen-space derivatives of the texel coordinate (texels per pixel is |det J|).
float pixelsPerTexel(vec2 texelCoord) {
    float texelsPerPixel = abs(dFdx(texelCoord).x * dFdy(texelCoord).y - dFdx(texelCoord).y * dFdy(texelCoord).x);
    return 1.0 / max(texelsPerPixel, 1e-12);
}
