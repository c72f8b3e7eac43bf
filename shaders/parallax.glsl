// Height fields over a frame made from derivatives: parallax occlusion (NORMAL_MAP 4) and the
// shading of displaced surfaces (NORMAL_MAP 5).
//
// Parallax occlusion mapping (Tatarchuk 2006; Sascha Willems' `parallaxmapping`): the view ray
// is marched through the height field in layers and the UV moved to where it first passes
// under the surface. The polygon is the field's top (a stored 1.0); a stored h lies
// (1 - h) * material.normal.x world units below it. material.normal.w is the layer count.
//
// The frame comes from screen-space derivatives of the position and UV, not from tangent
// streams: the exact dP/du and dP/dv of the triangle, in world units, so the depth scale is
// in world units like the displacement it stands in for.
#include "map_bindings.glsl"

float pom_height(vec2 uv, vec2 dx, vec2 dy) {
    // Explicit gradients: the loop is non-uniform, and the ray's UV jumps between layers.
    return textureGrad(sampler2D(normal_tex, normal_samp), uv, dx, dy).r;
}

// The surface frame at a pixel from screen-space derivatives of its position p and UV: the
// rows of the returned matrix's inverse are grad(u), grad(v) and n; its columns dP/du, dP/dv
// and n. `ok` is false where the UV mapping is degenerate.
mat3 uv_frame(vec3 p, vec2 uv, vec3 n, out bool ok) {
    vec3 px = dFdx(p);
    vec3 py = dFdy(p);
    vec2 ux = dFdx(uv);
    vec2 uy = dFdy(uv);
    // [dP/du dP/dv] = [px py] * inverse([ux uy]).
    float det = ux.x * uy.y - uy.x * ux.y;
    ok = abs(det) > 1e-20;
    if (!ok) {
        return mat3(1.0);
    }
    mat2 inv = mat2(uy.y, -ux.y, -uy.x, ux.x) / det;
    vec3 pu = px * inv[0][0] + py * inv[0][1];
    vec3 pv = px * inv[1][0] + py * inv[1][1];
    return mat3(pu, pv, n);
}

// The normal of the height field H = h * scale over the frame's surface at uv: n - grad(H),
// grad(u) and grad(v) the rows of the frame's inverse, dh/du and dh/dv by central differences
// one texel apart (exact for the bilinear field between texel centres).
vec3 height_normal(mat3 frame_inv, vec3 n, vec2 uv, float scale, vec2 dx, vec2 dy) {
    vec2 texel = 1.0 / vec2(textureSize(sampler2D(normal_tex, normal_samp), 0));
    float dhdu = (pom_height(uv + vec2(texel.x, 0.0), dx, dy) - pom_height(uv - vec2(texel.x, 0.0), dx, dy)) / (2.0 * texel.x);
    float dhdv = (pom_height(uv + vec2(0.0, texel.y), dx, dy) - pom_height(uv - vec2(0.0, texel.y), dx, dy)) / (2.0 * texel.y);
    vec3 grad_u = vec3(frame_inv[0][0], frame_inv[1][0], frame_inv[2][0]);
    vec3 grad_v = vec3(frame_inv[0][1], frame_inv[1][1], frame_inv[2][1]);
    return normalize(n - scale * (dhdu * grad_u + dhdv * grad_v));
}

#if NORMAL_MAP == 5
// A displaced surface: the frame is the undisplaced one (v_base), and the height field's
// gradient over it gives the displaced surface's normal (exactly, over a plane).
vec3 displaced_normal(vec3 normal, vec2 uv) {
    vec3 n = normalize(normal);
    bool ok;
    mat3 f = uv_frame(v_base, uv, n, ok);
    return ok ? height_normal(inverse(f), n, uv, material.normal.x, dFdx(uv), dFdy(uv)) : n;
}
#endif

vec3 parallax(vec3 normal, inout vec2 uv) {
    vec3 n = normalize(normal);
    vec2 ux = dFdx(uv);
    vec2 uy = dFdy(uv);
    bool ok;
    mat3 f = uv_frame(v_world, uv, n, ok);
    if (!ok) {
        return n;
    }
    // The view ray in (u, v, depth below the polygon) coordinates.
    mat3 frame_inv = inverse(f);
    vec3 ray = frame_inv * normalize(v_world - frame.eye.xyz);
    float depth_scale = material.normal.x;
    float layers = max(material.normal.w, 1.0);
    // ray.z < 0 going in; near grazing the march would run far, so its slope is limited.
    vec2 step_uv = ray.xy / max(-ray.z, 0.05) * (depth_scale / layers);
    float step_depth = depth_scale / layers;
    vec2 cur = uv;
    float ray_depth = 0.0;
    float surface_depth = (1.0 - pom_height(cur, ux, uy)) * depth_scale;
    float prev_gap = surface_depth;
    for (int i = 0; i < 64; i++) {
        if (float(i) >= layers || ray_depth >= surface_depth) {
            break;
        }
        prev_gap = surface_depth - ray_depth;
        cur += step_uv;
        ray_depth += step_depth;
        surface_depth = (1.0 - pom_height(cur, ux, uy)) * depth_scale;
    }
    // Between the last two layers, where the ray and the field cross (the "occlusion" in POM).
    // No step taken: the ray met the field at the polygon itself.
    float gap = ray_depth - surface_depth;
    float t = (prev_gap + gap) > 0.0 ? prev_gap / (prev_gap + gap) : 1.0;
    uv = ray_depth > 0.0 ? cur - step_uv * (1.0 - clamp(t, 0.0, 1.0)) : cur;
    return height_normal(frame_inv, n, uv, depth_scale, ux, uy);
}
