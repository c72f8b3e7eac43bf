//! Environment sources the cube-map tests write: known fields of direction, so a test can
//! say what every direction must show.

use std::path::Path;

use ashlar::model::cubemap::equirect_direction;

/// A smooth HDR equirectangular EXR, `w`×`w/2`: colour 0.5 + 0.5·d, so every direction has
/// its own.
pub fn write_gradient_exr(path: &Path, w: u32) {
    let h = w / 2;
    image::Rgba32FImage::from_fn(w, h, |x, y| {
        let d = equirect_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
        image::Rgba([0.5 + 0.5 * d.x as f32, 0.5 + 0.5 * d.y as f32, 0.5 + 0.5 * d.z as f32, 1.0])
    })
    .save(path)
    .unwrap();
}
