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

// The seed's `color * texture(Tex0, uv) * texture(Tex1, uv)`, one unit at a time.
vec4 apply_units(vec4 color, vec2 uv) {
#if UNITS > 0
    color = combine_unit(color, texture(sampler2D(tex0, samp0), unit_uv(uv, 0)), material.combine[0][0]);
#endif
#if UNITS > 1
    color = combine_unit(color, texture(sampler2D(tex1, samp1), unit_uv(uv, 1)), material.combine[0][1]);
#endif
#if UNITS > 2
    color = combine_unit(color, texture(sampler2D(tex2, samp2), unit_uv(uv, 2)), material.combine[0][2]);
#endif
#if UNITS > 3
    color = combine_unit(color, texture(sampler2D(tex3, samp3), unit_uv(uv, 3)), material.combine[0][3]);
#endif
#if UNITS > 4
    color = combine_unit(color, texture(sampler2D(tex4, samp4), unit_uv(uv, 4)), material.combine[1][0]);
#endif
#if UNITS > 5
    color = combine_unit(color, texture(sampler2D(tex5, samp5), unit_uv(uv, 5)), material.combine[1][1]);
#endif
#if UNITS > 6
    color = combine_unit(color, texture(sampler2D(tex6, samp6), unit_uv(uv, 6)), material.combine[1][2]);
#endif
#if UNITS > 7
    color = combine_unit(color, texture(sampler2D(tex7, samp7), unit_uv(uv, 7)), material.combine[1][3]);
#endif
    return color;
}
