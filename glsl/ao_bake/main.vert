// Baked AO's main pass: the scene's stream plus each vertex's place in its mesh's AO atlas
// (u, v, layer: one layer of a 2D array texture per mesh).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aAlbedo;
layout(location = 3) in vec3 aAtlas;

uniform mat4 uViewProjection;

out vec3 vWorldPos;
out vec3 vNormal;
out vec3 vAlbedo;
out vec3 vAtlas;

void main() {
    vWorldPos = aPosition;
    vNormal = aNormal;
    vAlbedo = aAlbedo;
    vAtlas = aAtlas;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
