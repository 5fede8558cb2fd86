// Test shader: fragment i of a row reads the shadow sampler at uPoints[i] = (s, t, reference).
uniform sampler2DShadow uMap;
uniform vec3 uPoints[64];
out vec4 outValue;

void main() {
    outValue = vec4(texture(uMap, uPoints[int(gl_FragCoord.x)]), 0.0, 0.0, 1.0);
}
