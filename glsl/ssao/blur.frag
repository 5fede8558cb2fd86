// Blurring SSAO's noise (A9, A10). BOX: the mean over a square the size of the noise tile,
// which averages every rotation once. BILATERAL: a 5×5 Gaussian whose weights fall with the
// view-depth difference, so AO does not bleed across silhouettes.
in vec2 vUv;

uniform sampler2D uAo;
uniform sampler2D uPosition;
uniform int uTile;

out vec4 outAo;

void main() {
    vec2 texel = 1.0 / vec2(textureSize(uAo, 0));
#ifdef BILATERAL
    float z0 = texture(uPosition, vUv).z;
    float sum = 0.0, weights = 0.0;
    for (int j = -2; j <= 2; ++j) {
        for (int i = -2; i <= 2; ++i) {
            vec2 uv = vUv + vec2(i, j) * texel;
            float dz = texture(uPosition, uv).z - z0;
            float w = exp(-float(i * i + j * j) / 4.5) * exp(-dz * dz / (0.01 * z0 * z0 + 1e-6));
            sum += w * texture(uAo, uv).r;
            weights += w;
        }
    }
    outAo = vec4(sum / weights);
#else
    float sum = 0.0;
    int lo = -uTile / 2;
    for (int j = 0; j < uTile; ++j) {
        for (int i = 0; i < uTile; ++i) {
            sum += texture(uAo, vUv + vec2(i + lo, j + lo) * texel).r;
        }
    }
    outAo = vec4(sum / float(uTile * uTile));
#endif
}
