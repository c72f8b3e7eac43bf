#version 450
// A height field (red channel) to a tangent-space normal map, one invocation per texel: central
// differences in texel units times the bump scale, wrapping at the edges (tiled maps), encoded
// (n + 1) / 2. The image is the uploaded one, already flipped, so +row is +v.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform texture2D heights;
layout(set = 0, binding = 1) uniform sampler height_sampler;
layout(set = 0, binding = 2, rgba8) uniform writeonly image2D normals;

layout(push_constant) uniform Push {
    uvec4 size;  // x, y: the image's size
    vec4 params; // x: scale
} pc;

float height_at(int x, int y) {
    int w = int(pc.size.x);
    int h = int(pc.size.y);
    ivec2 p = ivec2(((x % w) + w) % w, ((y % h) + h) % h);
    return texelFetch(sampler2D(heights, height_sampler), p, 0).r;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= int(pc.size.x) || p.y >= int(pc.size.y)) {
        return;
    }
    float dx = (height_at(p.x + 1, p.y) - height_at(p.x - 1, p.y)) * 0.5 * pc.params.x;
    float dy = (height_at(p.x, p.y + 1) - height_at(p.x, p.y - 1)) * 0.5 * pc.params.x;
    vec3 n = normalize(vec3(-dx, -dy, 1.0));
    imageStore(normals, p, vec4(n * 0.5 + 0.5, 1.0));
}
