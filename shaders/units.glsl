// Texture units 0..UNITS-1 as separate texture2D + sampler bindings: naga's GLSL front end
// has neither combined samplers nor arrays of textures, so each unit is spelled out.
#if UNITS > 0
layout(set = 1, binding = 1) uniform texture2D tex0;
layout(set = 1, binding = 2) uniform sampler samp0;
#endif
#if UNITS > 1
layout(set = 1, binding = 3) uniform texture2D tex1;
layout(set = 1, binding = 4) uniform sampler samp1;
#endif
#if UNITS > 2
layout(set = 1, binding = 5) uniform texture2D tex2;
layout(set = 1, binding = 6) uniform sampler samp2;
#endif
#if UNITS > 3
layout(set = 1, binding = 7) uniform texture2D tex3;
layout(set = 1, binding = 8) uniform sampler samp3;
#endif
#if UNITS > 4
layout(set = 1, binding = 9) uniform texture2D tex4;
layout(set = 1, binding = 10) uniform sampler samp4;
#endif
#if UNITS > 5
layout(set = 1, binding = 11) uniform texture2D tex5;
layout(set = 1, binding = 12) uniform sampler samp5;
#endif
#if UNITS > 6
layout(set = 1, binding = 13) uniform texture2D tex6;
layout(set = 1, binding = 14) uniform sampler samp6;
#endif
#if UNITS > 7
layout(set = 1, binding = 15) uniform texture2D tex7;
layout(set = 1, binding = 16) uniform sampler samp7;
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

void sample_units(vec2 uv) {
#if UNITS > 0
    unit_texel[0] = texture(sampler2D(tex0, samp0), unit_uv(uv, 0));
#endif
#if UNITS > 1
    unit_texel[1] = texture(sampler2D(tex1, samp1), unit_uv(uv, 1));
#endif
#if UNITS > 2
    unit_texel[2] = texture(sampler2D(tex2, samp2), unit_uv(uv, 2));
#endif
#if UNITS > 3
    unit_texel[3] = texture(sampler2D(tex3, samp3), unit_uv(uv, 3));
#endif
#if UNITS > 4
    unit_texel[4] = texture(sampler2D(tex4, samp4), unit_uv(uv, 4));
#endif
#if UNITS > 5
    unit_texel[5] = texture(sampler2D(tex5, samp5), unit_uv(uv, 5));
#endif
#if UNITS > 6
    unit_texel[6] = texture(sampler2D(tex6, samp6), unit_uv(uv, 6));
#endif
#if UNITS > 7
    unit_texel[7] = texture(sampler2D(tex7, samp7), unit_uv(uv, 7));
#endif
}

// A scalar map's value: one channel, or Rec. 709 luminance (material.channel).
float unit_scalar(vec4 t, uint channel) {
    if (channel == 4u) {
        return dot(t.rgb, vec3(0.2126, 0.7152, 0.0722));
    }
    return t[int(channel)];
}

// The surface after the units with a role: each multiplies the value it maps (MTL's rule).
Surface apply_roles(Surface s) {
    for (int i = 0; i < UNITS; i++) {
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
    }
    return s;
}

// The seed's `color * texture(Tex0, uv) * texture(Tex1, uv)`, one colour unit at a time.
vec4 apply_units(vec4 color) {
    for (int i = 0; i < UNITS; i++) {
        if (material.role[i / 4][i % 4] == 0u) {
            color = combine_unit(color, unit_texel[i], material.combine[i / 4][i % 4]);
        }
    }
    return color;
}
