// Nothing to write: the depth test writes gl_FragCoord.z into the depth attachment.
void main() {
}
