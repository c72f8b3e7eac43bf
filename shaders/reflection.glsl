// Environment mapping of a surface, as the seed describes it: from the normal and the ray to
// the eye, the direction of the incoming ray, looked up in the cube map. Needs frame.glsl,
// material.glsl and environment.glsl.

// Schlick's approximation of the Fresnel reflectance for a dielectric of this ior.
float schlick(float cos_theta, float ior) {
    float f0 = (ior - 1.0) / (ior + 1.0);
    f0 *= f0;
    return f0 + (1.0 - f0) * pow(1.0 - clamp(cos_theta, 0.0, 1.0), 5.0);
}

// Mixes the environment into the lit colour by the material's mix (1: environment only).
// With irradiance, the environment's diffuse light (Kd x E(n) / pi) replaces the scene's
// constant ambient (Ka x ambient) in the lit colour first; kd and ka are the surface's (a solid
// texture or a terrain scales them; texture units apply to the lit colour before this).
vec3 apply_environment(vec3 lit, vec3 normal, vec3 position, vec3 kd, vec3 ka) {
    uint mode = material.env_mode.x;
    if (material.env_mode.z == 1u) {
        vec3 n = normalize(normal);
        if (dot(n, frame.eye.xyz - position) < 0.0) {
            n = -n;
        }
        lit += kd * env_irradiance(n) - ka * frame.ambient.rgb;
    }
    if (mode == 4u) {
        // The object-space direction from the origin: normal_matrix is inverse(model)^T, so
        // its transpose takes world points back to object space.
        vec3 local = (transpose(object.normal_matrix) * vec4(position, 1.0)).xyz;
        return mix(lit, env_sample(local), material.env_params.y);
    }
    vec3 v = normalize(frame.eye.xyz - position);
    vec3 n = normalize(normal);
    // Meshes are drawn two-sided: shade the side the eye sees.
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    float ior = material.env_params.x;
    vec3 r = reflect(-v, n);
    vec3 reflected = vec3(0.0);
    if (mode != 2u) {
        // Glossy: the lobe of the material's own Ns (see README, "Glossy reflection and irradiance").
        reflected = material.env_mode.y == 1u
            ? env_sample_glossy(r, material.env_mode.w)
            : env_sample(r);
    }
    vec3 refracted = vec3(0.0);
    if (mode != 1u) {
        vec3 t = refract(-v, n, 1.0 / ior);
        // Total internal reflection returns zero: the light is reflected instead.
        refracted = dot(t, t) == 0.0 ? env_sample(r) : env_sample(t);
    }
    vec3 e = mode == 1u ? reflected : mode == 2u ? refracted : mix(refracted, reflected, schlick(dot(n, v), ior));
    return mix(lit, e, material.env_params.y);
}
