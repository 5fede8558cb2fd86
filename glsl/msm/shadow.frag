// MSM shadow pass (B2): the first four moments of the light-space depth, (z, z², z³, z⁴),
// in RGBA32F; filtered afterwards like VSM's moments (the shared prefilter).
out vec4 outMoments;

void main() {
    float z = gl_FragCoord.z;
    float z2 = z * z;
    outMoments = vec4(z, z2, z2 * z, z2 * z2);
}
