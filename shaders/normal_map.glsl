// The normal map (set 1, B_NORMAL_TEX and B_NORMAL_SAMP): the shading normal from the map's texel and the
// interpolated frame. NORMAL_MAP 1 is the seed's frame: T, B and N normalised after
// interpolation and N' = (2r-1) T + (2g-1) B + (2b-1) N. NORMAL_MAP 2 is MikkTSpace's: the
// bitangent is sign * cross(N, T) per pixel from the unnormalised interpolants, as bakers
// assume. material.normal: x strength, y green sign (+1 OpenGL, -1 DirectX), z 1 = object space.
#include "map_bindings.glsl"

#if NORMAL_MAP == 3
// Bump mapping from screen-space derivatives (Mikkelsen 2010): the height's gradient across
// the pixel, against the surface's own, tilts the normal. The height texture sits in the
// normal map's bindings; material.normal.x is the world height of a stored 1.0. v_base is the
// interpolated position.
vec3 mapped_normal(vec3 normal, vec2 uv) {
    float h = texture(sampler2D(normal_tex, normal_samp), uv).r * material.normal.x;
    vec3 sigma_s = dFdx(v_base);
    vec3 sigma_t = dFdy(v_base);
    vec3 n = normalize(normal);
    vec3 r1 = cross(sigma_t, n);
    vec3 r2 = cross(n, sigma_s);
    float det = dot(sigma_s, r1);
    vec3 grad = sign(det) * (dFdx(h) * r1 + dFdy(h) * r2);
    return normalize(abs(det) * n - grad);
}
#else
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
#endif
