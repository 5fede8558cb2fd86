// SSAO (A4–A9): Monte Carlo over a fixed set of points around the pixel's view-space
// position (A6), read from a small texture whose texels hold the points' coordinates (A7);
// a point is occluded when the depth buffer's surface at its screen position lies in front
// of it. HEMISPHERE orients the set along the normal (A5); otherwise Crytek's whole sphere
// without normals (A4), where a flat wall already hides half the points, so the visible
// fraction is doubled. ROTATION 1 turns the set about the normal (the view axis for the
// sphere) by an angle from a tiled noise texture, ROTATION 2 from a hash of the pixel (A9);
// ROTATION 0 uses the same set everywhere: K of N visible takes N + 1 values (A8, banding).
in vec2 vUv;

uniform sampler2D uPosition;
uniform sampler2D uNormal;
uniform sampler2D uKernel;
uniform sampler2D uNoise;
uniform mat4 uProjection;
uniform float uRadius;
uniform float uBias;

out vec4 outAo;

float hashAngle(vec2 p) {
    // Dave Hoskins' hash without sine: stable across drivers.
    vec3 p3 = fract(vec3(p.xyx) * 0.1031);
    p3 += dot(p3, p3.yzx + 33.33);
    return fract((p3.x + p3.y) * p3.z) * 6.2831853;
}

vec2 rotationAngle() {
#if ROTATION == 1
    vec2 tile = vec2(textureSize(uNoise, 0));
    return texture(uNoise, gl_FragCoord.xy / tile).xy;
#elif ROTATION == 2
    float a = hashAngle(gl_FragCoord.xy);
    return vec2(cos(a), sin(a));
#else
    return vec2(1.0, 0.0);
#endif
}

void main() {
    vec4 position = texture(uPosition, vUv);
    if (position.w == 0.0) {
        outAo = vec4(1.0);
        return;
    }
    vec3 p = position.xyz;
    vec3 n = normalize(texture(uNormal, vUv).xyz);
    vec2 cs = rotationAngle();
#ifdef HEMISPHERE
    // A basis around the normal, turned about it by the rotation angle.
    vec3 helper = abs(n.z) < 0.9 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 t0 = normalize(cross(helper, n));
    vec3 b0 = cross(n, t0);
    vec3 t = cs.x * t0 + cs.y * b0;
    vec3 b = cross(n, t);
    mat3 basis = mat3(t, b, n);
#else
    // Crytek: the sphere turned about the view axis; no normal.
    mat3 basis = mat3(vec3(cs.x, cs.y, 0.0), vec3(-cs.y, cs.x, 0.0), vec3(0.0, 0.0, 1.0));
#endif
    float occluded = 0.0;
    for (int i = 0; i < SAMPLES; ++i) {
        vec3 s = p + basis * texelFetch(uKernel, ivec2(i, 0), 0).xyz * uRadius;
        vec4 clip = uProjection * vec4(s, 1.0);
        vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
        vec4 scene = texture(uPosition, uv);
        if (scene.w == 0.0) continue;
        float weight = 1.0;
#if RANGE_CHECK
        // A surface much nearer the camera than the radius is not what occludes this point.
        float range = clamp(uRadius / abs(p.z - scene.z), 0.0, 1.0);
        weight = range >= 1.0 ? 1.0 : smoothstep(0.0, 1.0, range);
#endif
        occluded += (scene.z >= s.z + uBias ? 1.0 : 0.0) * weight;
    }
    float visible = 1.0 - occluded / float(SAMPLES);
#ifndef HEMISPHERE
    visible = min(1.0, 2.0 * visible);
#endif
    outAo = vec4(visible);
}
