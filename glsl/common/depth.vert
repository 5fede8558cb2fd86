// Depth-only passes: the shadow maps' own depth, and the bare floor they are timed against.
layout(location = 0) in vec3 aPosition;

uniform mat4 uViewProjection;

void main() {
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
