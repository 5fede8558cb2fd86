// Shadow pass for a filtered cube (--hardware-pcf): the face's own projection (P1-P5) places
// and clips the fragment; its world position goes on to the fragment shader, which stores
// the distance to the light instead of the face's perspective depth.
layout(location = 0) in vec3 aPosition;

uniform mat4 uViewProjection;

out vec3 vWorldPos;

void main() {
    vWorldPos = aPosition;
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
