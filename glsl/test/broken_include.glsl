// Test include with a deliberate error (see compile_error.frag).
vec3 broken() {
    vec3 v = vec3(1.0);
    return v * undeclared_name;
}
