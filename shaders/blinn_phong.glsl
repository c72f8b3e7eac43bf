// Blinn-Phong over the frame's directional lights. Inputs are world-space and need not be unit.
// `Surface` holds the material's values after the units that scale them (map_Ka, map_Ks,
// map_Ns, map_Ke, map_d; see units.glsl) or the solid texture that scales Kd and Ka.
struct Surface {
    vec3 kd;
    vec3 ka;
    vec3 ks;
    float ns;
    vec3 ke;
    float alpha;
};

Surface material_surface() {
    return Surface(material.diffuse.rgb, material.ambient.rgb, material.specular.rgb, material.specular.a, material.emission.rgb, material.diffuse.a);
}

vec3 blinn_phong(vec3 normal, vec3 position, Surface s) {
    vec3 n = normalize(normal);
    vec3 v = normalize(frame.eye.xyz - position);
    vec3 color = s.ka * frame.ambient.rgb;
    for (uint i = 0u; i < frame.counts.x; i++) {
        vec3 l = -normalize(frame.lights[i].direction.xyz);
        float ndotl = max(dot(n, l), 0.0);
        vec3 h = normalize(l + v);
        // No highlight on the side facing away from the light.
        float spec = ndotl > 0.0 ? pow(max(dot(n, h), 0.0), max(s.ns, 1.0)) : 0.0;
        color += frame.lights[i].color.rgb
            * (s.kd * ndotl + s.ks * spec);
    }
    return color;
}
