// The normal map's bindings in the material set (B_NORMAL_TEX and B_NORMAL_SAMP): a normal map, or the heights a
// bump map, parallax occlusion or displacement reads. One declaration for every stage.
layout(set = SET_MATERIAL, binding = B_NORMAL_TEX) uniform texture2D normal_tex;
layout(set = SET_MATERIAL, binding = B_NORMAL_SAMP) uniform sampler normal_samp;
