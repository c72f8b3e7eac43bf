#version 450
// frame.glsl is included though unused here: set 0 and the push-constant range must be
// defined as in the mesh pipelines, so that one frame set serves both.
#include "frame.glsl"
#include "environment.glsl"

layout(location = 0) in vec3 v_ray;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(env_sample(v_ray), 1.0);
}
