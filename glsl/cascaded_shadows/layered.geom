// --layered: every cascade in one pass. The vertex shader (common/depth.vert with an identity
// matrix) passes world positions through; this shader runs once per cascade (invocations = K,
// GLSL 4.00 / ARB_gpu_shader5) and sends the triangle, through that cascade's matrix, to the
// array layer of the same index (gl_Layer).
#extension GL_ARB_gpu_shader5 : require
layout(triangles, invocations = CASCADES) in;
layout(triangle_strip, max_vertices = 3) out;

uniform mat4 uCascadeViewProjection[CASCADES];

void main() {
    for (int i = 0; i < 3; ++i) {
        gl_Layer = gl_InvocationID;
        gl_Position = uCascadeViewProjection[gl_InvocationID] * gl_in[i].gl_Position;
        gl_ClipDistance[0] = gl_in[i].gl_ClipDistance[0];
        EmitVertex();
    }
    EndPrimitive();
}
