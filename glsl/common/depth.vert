// Depth-only passes: the shadow maps' own depth, and the bare floor they are timed against.
layout(location = 0) in vec3 aPosition;

uniform mat4 uViewProjection;
// Kept where dot(uClipPlane, position) >= 0, when GL_CLIP_DISTANCE0 is enabled (PSM: w > 0 of
// the virtual camera); ignored otherwise.
uniform vec4 uClipPlane;

void main() {
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
    gl_ClipDistance[0] = dot(uClipPlane, vec4(aPosition, 1.0));
}
