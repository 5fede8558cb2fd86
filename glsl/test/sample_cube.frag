// Test shader: fragment i of a row reads the cube map in direction uDirections[i].
uniform samplerCube uCube;
uniform vec3 uDirections[64];
out vec4 outDirection;

void main() {
    int i = int(gl_FragCoord.x);
    outDirection = vec4(texture(uCube, uDirections[i]).xyz, 1.0);
}
