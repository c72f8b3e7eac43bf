//! Colour-space conversion: the sRGB transfer function and its inverse (IEC 61966-2-1), used by
//! the CPU mip chain, the texture decoders, the CPU references and the tools. A leaf every layer
//! may use; it knows nothing of Vulkan.

/// The sRGB transfer function's inverse: encoded 0..1 to linear light.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function: linear light 0..1 to encoded.
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}
