// The normal map's bindings in the material set (17 and 18): a normal map, or the heights a
// bump map, parallax occlusion or displacement reads. One declaration for every stage.
layout(set = 1, binding = 17) uniform texture2D normal_tex;
layout(set = 1, binding = 18) uniform sampler normal_samp;
