// Blinn-Phong over the frame's directional lights. Inputs are world-space and need not be unit.
vec3 blinn_phong(vec3 normal, vec3 position) {
    vec3 n = normalize(normal);
    vec3 v = normalize(frame.eye.xyz - position);
    vec3 color = material.ambient.rgb * frame.ambient.rgb;
    for (uint i = 0u; i < frame.counts.x; i++) {
        vec3 l = -normalize(frame.lights[i].direction.xyz);
        float ndotl = max(dot(n, l), 0.0);
        vec3 h = normalize(l + v);
        // No highlight on the side facing away from the light.
        float spec = ndotl > 0.0 ? pow(max(dot(n, h), 0.0), max(material.specular.a, 1.0)) : 0.0;
        color += frame.lights[i].color.rgb
            * (material.diffuse.rgb * ndotl + material.specular.rgb * spec);
    }
    return color;
}
