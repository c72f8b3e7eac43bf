// Texture units as separate texture2D + sampler bindings: naga's GLSL front end has neither
// combined samplers nor arrays of textures, so each slot is spelled out. A textured variant
// (UNITS = 1) binds all MAX_UNITS slots and samples the first material.flags.z of them; the
// upload fills the slots past the material's count with unit 0, so every binding is valid.
// One variant for every count keeps mesh.frag at 48 variants. The branches on the count are
// uniform, so a GPU skips the slots past it; lavapipe runs them masked, which costs a 1- or
// 2-unit draw up to about 1.5x against the per-count variants this replaced (README, Shaders).
#if UNITS
layout(set = SET_MATERIAL, binding = B_UNIT0_TEX) uniform texture2D tex0;
layout(set = SET_MATERIAL, binding = B_UNIT0_SAMP) uniform sampler samp0;
layout(set = SET_MATERIAL, binding = B_UNIT1_TEX) uniform texture2D tex1;
layout(set = SET_MATERIAL, binding = B_UNIT1_SAMP) uniform sampler samp1;
layout(set = SET_MATERIAL, binding = B_UNIT2_TEX) uniform texture2D tex2;
layout(set = SET_MATERIAL, binding = B_UNIT2_SAMP) uniform sampler samp2;
layout(set = SET_MATERIAL, binding = B_UNIT3_TEX) uniform texture2D tex3;
layout(set = SET_MATERIAL, binding = B_UNIT3_SAMP) uniform sampler samp3;
layout(set = SET_MATERIAL, binding = B_UNIT4_TEX) uniform texture2D tex4;
layout(set = SET_MATERIAL, binding = B_UNIT4_SAMP) uniform sampler samp4;
layout(set = SET_MATERIAL, binding = B_UNIT5_TEX) uniform texture2D tex5;
layout(set = SET_MATERIAL, binding = B_UNIT5_SAMP) uniform sampler samp5;
layout(set = SET_MATERIAL, binding = B_UNIT6_TEX) uniform texture2D tex6;
layout(set = SET_MATERIAL, binding = B_UNIT6_SAMP) uniform sampler samp6;
layout(set = SET_MATERIAL, binding = B_UNIT7_TEX) uniform texture2D tex7;
layout(set = SET_MATERIAL, binding = B_UNIT7_SAMP) uniform sampler samp7;
#endif
vec2 unit_uv(vec2 uv, int i) {
    return uv * material.uv[i].xy + material.uv[i].zw;
}

vec4 combine_unit(vec4 color, vec4 t, uint op) {
    if (op == 1u) {
        return vec4(mix(color.rgb, t.rgb, t.a), color.a);
    }
    if (op == 2u) {
        return vec4(color.rgb + t.rgb, color.a);
    }
    return color * t;
}

// Each unit's texel, sampled once before lighting: units with a role (map_Ka, map_Ks, map_Ns,
// map_Ke, map_d) change the surface that is lit, the others combine with the lit colour.
vec4 unit_texel[MAX_UNITS];

// The material's unit count: a uniform, so every branch on it is dynamically uniform and the
// implicit derivatives of texture() stay defined.
int unit_count() {
    return int(material.flags.z);
}

void sample_units(vec2 uv) {
#if UNITS
    int n = unit_count();
    if (n > 0) {
        unit_texel[0] = texture(sampler2D(tex0, samp0), unit_uv(uv, 0));
    }
    if (n > 1) {
        unit_texel[1] = texture(sampler2D(tex1, samp1), unit_uv(uv, 1));
    }
    if (n > 2) {
        unit_texel[2] = texture(sampler2D(tex2, samp2), unit_uv(uv, 2));
    }
    if (n > 3) {
        unit_texel[3] = texture(sampler2D(tex3, samp3), unit_uv(uv, 3));
    }
    if (n > 4) {
        unit_texel[4] = texture(sampler2D(tex4, samp4), unit_uv(uv, 4));
    }
    if (n > 5) {
        unit_texel[5] = texture(sampler2D(tex5, samp5), unit_uv(uv, 5));
    }
    if (n > 6) {
        unit_texel[6] = texture(sampler2D(tex6, samp6), unit_uv(uv, 6));
    }
    if (n > 7) {
        unit_texel[7] = texture(sampler2D(tex7, samp7), unit_uv(uv, 7));
    }
#endif
}
// A scalar map's value: one channel, or Rec. 709 luminance (material.channel).
float unit_scalar(vec4 t, uint channel) {
    if (channel == 4u) {
        return dot(t.rgb, vec3(0.2126, 0.7152, 0.0722));
    }
    return t[int(channel)];
}

// Unit i's role applied to the surface: each multiplies the value it maps (MTL's rule). The
// callers below pass constant indices, one guarded call per slot, rather than looping to the
// run-time count, so unit_texel is never indexed dynamically and can stay in registers.
Surface apply_role(Surface s, int i) {
    uint role = material.role[i / 4][i % 4];
    vec4 t = unit_texel[i];
    float x = unit_scalar(t, material.channel[i / 4][i % 4]);
    if (role == 1u) {
        s.ka *= t.rgb;
    } else if (role == 2u) {
        s.ks *= t.rgb;
    } else if (role == 3u) {
        s.ns *= x;
    } else if (role == 4u) {
        s.ke *= t.rgb;
    } else if (role == 5u) {
        s.alpha *= x;
    }
    return s;
}

// The surface after the units with a role.
Surface apply_roles(Surface s) {
    int n = unit_count();
    if (n > 0) {
        s = apply_role(s, 0);
    }
    if (n > 1) {
        s = apply_role(s, 1);
    }
    if (n > 2) {
        s = apply_role(s, 2);
    }
    if (n > 3) {
        s = apply_role(s, 3);
    }
    if (n > 4) {
        s = apply_role(s, 4);
    }
    if (n > 5) {
        s = apply_role(s, 5);
    }
    if (n > 6) {
        s = apply_role(s, 6);
    }
    if (n > 7) {
        s = apply_role(s, 7);
    }
    return s;
}

// Unit i, if it has no role, combined with the lit colour.
vec4 apply_unit(vec4 color, int i) {
    if (material.role[i / 4][i % 4] == 0u) {
        return combine_unit(color, unit_texel[i], material.combine[i / 4][i % 4]);
    }
    return color;
}

// The seed's `color * texture(Tex0, uv) * texture(Tex1, uv)`, one colour unit at a time.
vec4 apply_units(vec4 color) {
    int n = unit_count();
    if (n > 0) {
        color = apply_unit(color, 0);
    }
    if (n > 1) {
        color = apply_unit(color, 1);
    }
    if (n > 2) {
        color = apply_unit(color, 2);
    }
    if (n > 3) {
        color = apply_unit(color, 3);
    }
    if (n > 4) {
        color = apply_unit(color, 4);
    }
    if (n > 5) {
        color = apply_unit(color, 5);
    }
    if (n > 6) {
        color = apply_unit(color, 6);
    }
    if (n > 7) {
        color = apply_unit(color, 7);
    }
    return color;
}
