// The normal map (set 1, bindings 17 and 18): the shading normal from the map's texel and the
// interpolated frame. NORMAL_MAP 1 is the seed's frame: T, B and N normalised after
// interpolation and N' = (2r-1) T + (2g-1) B + (2b-1) N. NORMAL_MAP 2 is MikkTSpace's: the
// bitangent is sign * cross(N, T) per pixel from the unnormalised interpolants, as bakers
// assume. material.normal: x strength, y green sign (+1 OpenGL, -1 DirectX), z 1 = object space.
layout(set = 1, binding = 17) uniform texture2D normal_tex;
layout(set = 1, binding = 18) uniform sampler normal_samp;

vec3 mapped_normal(vec3 normal, vec2 uv) {
    vec3 t = texture(sampler2D(normal_tex, normal_samp), uv).rgb * 2.0 - 1.0;
    t.y *= material.normal.y;
    t.xy *= material.normal.x;
    // Filtering averages unit vectors into shorter ones: renormalise the texel first.
    t = normalize(t);
    if (material.normal.z == 1.0) {
        return normalize(mat3(object.normal_matrix) * t);
    }
#if NORMAL_MAP == 1
    vec3 T = normalize(v_tangent);
    vec3 B = normalize(v_bitangent);
    vec3 N = normalize(normal);
    return normalize(t.x * T + t.y * B + t.z * N);
#else
    vec3 B = v_tangent.w * cross(normal, v_tangent.xyz);
    return normalize(t.x * v_tangent.xyz + t.y * B + t.z * normal);
#endif
}
