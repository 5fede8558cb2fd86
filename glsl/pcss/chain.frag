// PCSS's hierarchical blocker search (B3, `--blocker-search hierarchical`): one level of the
// chain. A texel of level k covers 2^k x 2^k texels of the depth map and holds the plane
// through their depths, (z at its centre, dz/du, dz/dv), and how far below that plane the
// map may lie anywhere on its area (rmin <= 0, nearest taps read a texel's depth over its
// whole square). A min/max chain of the depths alone cannot clear a receiver that slopes
// away from the light: the receiver is itself in the map, its own texels lie below its
// depth at the pixel, and only the plane through them tells them from blockers.
#ifdef FROM_DEPTH
// Level 2 reads the depth map (4 x 4 texels a texel of the chain).
uniform sampler2D uDepth;
#else
// Level k reads level k - 1: the chain's only readable mip while this one is drawn.
uniform sampler2D uChain;
#endif
// Level k > 2: its children's side, map units (2^(k - 1) texels of the map).
uniform float uChildSide;
// Level 2: the map's side, texels.
uniform int uMapSize;

out vec4 outPlane;

void main() {
#ifdef FROM_DEPTH
    // Level 2 straight from the map (a level 1 would cost a pass over a quarter of the
    // map's texels for squares of two texels): the plane through 4 x 4 texels by least
    // squares, each texel's depth held over its whole square.
    ivec2 base = ivec2(gl_FragCoord.xy) * 4;
    float depth[16];
    bool outside = false;
    float z = 0.0;
    vec2 g = vec2(0.0);
    for (int i = 0; i < 16; ++i) {
        ivec2 t = base + ivec2(i % 4, i / 4);
        // A map whose side is no power of two leaves the chain's last texels partly off it.
        outside = outside || t.x >= uMapSize || t.y >= uMapSize;
        depth[i] = texelFetch(uDepth, min(t, ivec2(uMapSize - 1)), 0).r;
        z += depth[i] / 16.0;
        // Offsets −1.5 … 1.5 texels: their squares sum to 20 along each axis.
        g += depth[i] * (vec2(i % 4, i / 4) - 1.5) / 20.0;
    }
    float rmin = 0.0;
    for (int i = 0; i < 16; ++i) {
        rmin = min(rmin, depth[i] - (z + dot(g, vec2(i % 4, i / 4) - 1.5)));
    }
    // g per texel to per map unit; a tap anywhere on a texel's square: half a texel's rise.
    rmin -= (abs(g.x) + abs(g.y)) * 0.5;
    outPlane = vec4(z, g * float(uMapSize), outside ? -1e30 : rmin);
#else
    ivec2 base = ivec2(gl_FragCoord.xy) * 2;
    vec4 child[4];
    for (int i = 0; i < 4; ++i) {
        child[i] = texelFetch(uChain, base + ivec2(i & 1, i >> 1), 0);
    }
    // The plane through the four children's centres (least squares), z at the centre.
    float s = uChildSide;
    vec2 g = vec2(child[1].x - child[0].x + child[3].x - child[2].x, child[2].x - child[0].x + child[3].x - child[1].x)
           / (2.0 * s);
    float z = 0.25 * (child[0].x + child[1].x + child[2].x + child[3].x);
    // Each child's plane and its own rmin, seen from this plane: over the child's square the
    // difference of two planes dips by the gradients' difference times half the side.
    float rmin = 0.0;
    for (int i = 0; i < 4; ++i) {
        vec2 offset = (vec2(i & 1, i >> 1) - 0.5) * s;
        float below = child[i].x - (z + dot(g, offset)) + child[i].w
                    - (abs(child[i].y - g.x) + abs(child[i].z - g.y)) * 0.5 * s;
        rmin = min(rmin, below);
    }
    outPlane = vec4(z, g, rmin);
#endif
}
