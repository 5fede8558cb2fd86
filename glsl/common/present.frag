// The viewer's debug views: a single-channel buffer (the shadow factor, AO) shown grey.
in vec2 vUv;
uniform sampler2D uImage;
out vec4 outColor;

void main() {
    float v = texture(uImage, vUv).r;
    outColor = vec4(v, v, v, 1.0);
}
