// Cube-face geometry shared by the compute passes that write cube faces through a 2D-array
// view: the direction through (s, t) of a face, as the Vulkan spec's face selection inverts
// (layers +X, -X, +Y, -Y, +Z, -Z). Mirrors `model::cubemap::direction`.
vec3 face_direction(uint face, float s, float t) {
    float sc = 2.0 * s - 1.0;
    float tc = 2.0 * t - 1.0;
    if (face == 0u) return vec3(1.0, -tc, -sc);
    if (face == 1u) return vec3(-1.0, -tc, sc);
    if (face == 2u) return vec3(sc, 1.0, tc);
    if (face == 3u) return vec3(sc, -1.0, -tc);
    if (face == 4u) return vec3(sc, -tc, 1.0);
    return vec3(-sc, -tc, -1.0);
}
