// Test shader: the error sits in the included file, on its line 4; the compile error must
// name glsl/test/broken_include.glsl:4, not a line of the expanded source.
#include "test/broken_include.glsl"
out vec4 outColor;
void main() {
    outColor = vec4(broken(), 1.0);
}
