// Blinn-Phong material from the MTL values: set 1, binding 0.
// Mirrors `render::uniforms::MaterialUniforms`.
layout(set = 1, binding = 0) uniform Material {
    vec4 ambient;   // rgb: Ka
    vec4 diffuse;   // rgb: Kd, a: d (dissolve)
    vec4 specular;  // rgb: Ks, a: Ns (shininess)
} material;
