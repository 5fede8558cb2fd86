// The scene's vertex stream (position, normal, albedo), shared by every main pass.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aAlbedo;

uniform mat4 uViewProjection;
// A directional light's map (common/directional.glsl); unset and unread elsewhere, and then
// the linker drops vLightClip.
uniform mat4 uLightViewProjection;

out vec3 vWorldPos;
out vec3 vNormal;
out vec3 vAlbedo;
out vec4 vLightClip;

void main() {
    // Scene vertices are already in world space (the scene bakes each object's transform).
    vWorldPos = aPosition;
    vNormal = aNormal;
    vAlbedo = aAlbedo;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
    vLightClip = uLightViewProjection * vec4(aPosition, 1.0);
}
