#version 450
// Adaptive displacement (issue 11 §5), stage 1 of 3: tessellate.vert -> .tesc -> .tese, then
// mesh.frag. The control points stay in object space (the evaluation stage places them and
// displaces in world space);
// gl_Position is the clip-space point the control stage measures edges and culls with,
// computed once per vertex rather than once per patch corner.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
// Welded per position, so every copy of a position split at a UV seam displaces alike.
layout(location = 3) in vec2 in_disp_uv;
layout(location = 4) in vec3 in_disp_dir;

layout(location = 0) out vec3 c_position;
layout(location = 1) out vec3 c_normal;
layout(location = 2) out vec2 c_uv;
layout(location = 3) out vec2 c_disp_uv;
layout(location = 4) out vec3 c_disp_dir;
// The draw's first triangle (its firstInstance), so the control stage finds each patch's seam
// flags: gl_PrimitiveID counts from 0 in every draw.
layout(location = 5) flat out uint c_first;

void main() {
    c_position = in_position;
    c_normal = in_normal;
    c_uv = in_uv;
    c_disp_uv = in_disp_uv;
    c_disp_dir = in_disp_dir;
    c_first = uint(gl_InstanceIndex);
    gl_Position = frame.view_proj * (object.model * vec4(in_position, 1.0));
}
