in vec3 vViewPos;
in vec3 vViewNormal;

layout(location = 0) out vec4 outPosition;
layout(location = 1) out vec4 outNormal;

void main() {
    vec3 n = normalize(vViewNormal);
    // Facing the camera (which sits at the view-space origin): OBJ files wind both ways.
    if (dot(n, -vViewPos) < 0.0) n = -n;
    outPosition = vec4(vViewPos, 1.0);
    outNormal = vec4(n, 1.0);
}
