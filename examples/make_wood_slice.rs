//! Writes `examples/wood-slice.png`, the 2D wood image `wood-cylinder.toml` pastes by UVs on a
//! cylinder for comparison with the solid textures: the same wood (`SolidTexture::new`'s
//! defaults) in the horizontal cross-section y = 0, from ashlar's f64 reference, sRGB-encoded.
//! `cargo run --release --example make_wood_slice [-- OUT.png [SIZE]]`
use ashlar::model::{SolidPattern, SolidTexture};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).map_or("examples/wood-slice.png", String::as_str);
    let size: u32 = args.get(2).map_or(Ok(256), |s| s.parse())?;
    let wood = SolidTexture::new(SolidPattern::Wood);
    let encode = |c: f64| {
        let s = if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
        (s.clamp(0.0, 1.0) * 255.0).round() as u8
    };
    let mut rgb = Vec::with_capacity((size * size * 3) as usize);
    for j in 0..size {
        for i in 0..size {
            // Texel centres over [-1, 1]², x right and z down the image, as the cylinder's cap UVs run.
            let x = (i as f64 + 0.5) / size as f64 * 2.0 - 1.0;
            let z = (j as f64 + 0.5) / size as f64 * 2.0 - 1.0;
            let c = wood.color(wood.value([x, 0.0, z], 2.0 / size as f64));
            rgb.extend(c.map(encode));
        }
    }
    image::save_buffer(out, &rgb, size, size, image::ExtendedColorType::Rgb8)?;
    println!("wrote {out} ({size}x{size})");
    Ok(())
}
