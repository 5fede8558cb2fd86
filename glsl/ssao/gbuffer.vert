// SSAO's G-buffer pass: view-space position and normal of every pixel (A4: only what
// reaches the screen is used).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;

uniform mat4 uView;
uniform mat4 uProjection;

out vec3 vViewPos;
out vec3 vViewNormal;

void main() {
    vec4 p = uView * vec4(aPosition, 1.0);
    vViewPos = p.xyz;
    vViewNormal = mat3(uView) * aNormal;
    gl_Position = uProjection * p;
}
