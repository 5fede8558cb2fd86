// Test shader: each fragment of a cube face writes the world direction it stands for,
// unprojected through the inverse of that face's view-projection.
in vec2 vUv;
uniform mat4 uInverseViewProjection;
uniform vec3 uLightPos;
out vec4 outDirection;

void main() {
    vec4 world = uInverseViewProjection * vec4(vUv * 2.0 - 1.0, 0.5, 1.0);
    outDirection = vec4(normalize(world.xyz / world.w - uLightPos), 1.0);
}
