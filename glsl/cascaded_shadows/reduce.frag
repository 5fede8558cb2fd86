// SDSM (B4), one step of the min/max reduction: each texel keeps the nearest and farthest
// depth of 4x4 texels of the level before. The first level reads the camera's depth buffer,
// where 1.0 is the cleared background and counts for neither; an empty texel is (1, 0).
uniform sampler2D uSource;
uniform int uFromDepth;

out vec2 outMinMax;

void main() {
    ivec2 size = textureSize(uSource, 0);
    ivec2 base = ivec2(gl_FragCoord.xy) * 4;
    vec2 range = vec2(1.0, 0.0);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) {
            ivec2 p = base + ivec2(x, y);
            if (p.x >= size.x || p.y >= size.y) continue;
            vec4 t = texelFetch(uSource, p, 0);
            vec2 v = uFromDepth == 1 ? (t.r < 1.0 ? t.rr : vec2(1.0, 0.0)) : t.rg;
            range = vec2(min(range.x, v.x), max(range.y, v.y));
        }
    }
    outMinMax = range;
}
