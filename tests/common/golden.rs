//! Golden-image checks through `ashlar_diff`: FLIP mean ≤ 0.01 and at most 0.1% of pixels more
//! than 5/255 off. `ASHLAR_BLESS=1` rewrites the golden; a mismatch writes the actual image,
//! the FLIP map and the triptych to `target/golden-diffs/`.

use std::path::PathBuf;

use ashlar_diff::{triptych, write_png};
use ashlar::render::{write_png as write_frame, Frame};
use image::RgbImage;

pub fn rgb(frame: &Frame) -> RgbImage {
    let rgb: Vec<u8> = frame.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    RgbImage::from_raw(frame.width, frame.height, rgb).expect("frame size")
}

/// Whether two frames agree under the golden rule, with a message when not.
pub fn agree(expected: &Frame, actual: &Frame) -> Result<(), String> {
    let (flip, abs) = ashlar_diff::golden_check(&rgb(expected), &rgb(actual)).map_err(|e| e.to_string())?;
    if flip.passed && abs.passed {
        Ok(())
    } else {
        Err(format!("{}; {}", flip.line(), abs.line()))
    }
}

fn golden_path(name: &str) -> PathBuf {
    super::manifest_dir().join("tests/golden").join(format!("{name}.png"))
}

/// Compares `actual` with `tests/golden/NAME.png`, or writes it when blessing.
pub fn check(name: &str, actual: &Frame) {
    let path = golden_path(name);
    if std::env::var_os("ASHLAR_BLESS").is_some_and(|v| v != "0") {
        write_frame(&path, actual).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    assert!(
        path.exists(),
        "no golden {}; render it on purpose with ASHLAR_BLESS=1 and commit it with the reason",
        path.display()
    );
    let expected = ashlar_diff::load(&path, [0, 0, 0]).unwrap();
    let actual_rgb = rgb(actual);
    let (flip, abs) = ashlar_diff::golden_check(&expected, &actual_rgb).unwrap_or_else(|e| panic!("{name}: {e}"));
    if !(flip.passed && abs.passed) {
        let dir = super::target_dir().join("golden-diffs");
        std::fs::create_dir_all(&dir).unwrap();
        write_frame(&dir.join(format!("{name}-actual.png")), actual).unwrap();
        write_png(&dir.join(format!("{name}-flip.png")), &flip.diff_image).unwrap();
        write_png(&dir.join(format!("{name}-triptych.png")), &triptych(&expected, &flip.diff_image, &actual_rgb)).unwrap();
        panic!("{name}: {}; {}; actual, FLIP map and triptych in {}", flip.line(), abs.line(), dir.display());
    }
}
