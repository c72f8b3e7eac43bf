//! Golden-image checks. `ASHLAR_BLESS=1` rewrites the golden; a mismatch writes the actual
//! image and a difference image to `target/golden-diffs/`.
//!
//! The comparison is per channel: at most 0.1% of pixels may differ by more than 5/255
//! (Filament's renderdiff rule). `compare` is the one place to swap for the diff module.

use std::path::PathBuf;

use ashlar::render::{png, Frame};

pub const PIXEL_TOLERANCE: u8 = 5;
pub const MAX_FAILING_FRACTION: f64 = 0.001;

#[derive(Debug)]
pub struct Comparison {
    pub max_diff: u8,
    pub failing_fraction: f64,
    pub diff: Frame,
}

impl Comparison {
    pub fn passes(&self) -> bool {
        self.failing_fraction <= MAX_FAILING_FRACTION
    }
}

pub fn compare(expected: &Frame, actual: &Frame) -> Comparison {
    assert_eq!((expected.width, expected.height), (actual.width, actual.height), "image sizes differ");
    let mut failing = 0usize;
    let mut max_diff = 0u8;
    let mut diff = Vec::with_capacity(actual.rgba.len());
    for (e, a) in expected.rgba.chunks_exact(4).zip(actual.rgba.chunks_exact(4)) {
        let d = e.iter().zip(a).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        max_diff = max_diff.max(d);
        if d > PIXEL_TOLERANCE {
            failing += 1;
        }
        // Red where over tolerance, grey scaled by the difference elsewhere.
        let v = d.saturating_mul(16);
        diff.extend_from_slice(&if d > PIXEL_TOLERANCE { [255, 0, 0, 255] } else { [v, v, v, 255] });
    }
    let pixels = (actual.width * actual.height) as f64;
    Comparison {
        max_diff,
        failing_fraction: failing as f64 / pixels,
        diff: Frame { width: actual.width, height: actual.height, rgba: diff },
    }
}

pub fn load_png(path: &std::path::Path) -> Frame {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8();
    Frame { width: img.width(), height: img.height(), rgba: img.into_raw() }
}

fn golden_path(name: &str) -> PathBuf {
    super::manifest_dir().join("tests/golden").join(format!("{name}.png"))
}

/// Compares `actual` with `tests/golden/NAME.png`, or writes it when blessing.
pub fn check(name: &str, actual: &Frame) {
    let path = golden_path(name);
    if std::env::var_os("ASHLAR_BLESS").is_some_and(|v| v != "0") {
        png::write_png(&path, actual).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    assert!(
        path.exists(),
        "no golden {}; render it on purpose with ASHLAR_BLESS=1 and commit it with the reason",
        path.display()
    );
    let expected = load_png(&path);
    let c = compare(&expected, actual);
    if !c.passes() {
        let dir = super::target_dir().join("golden-diffs");
        std::fs::create_dir_all(&dir).unwrap();
        png::write_png(&dir.join(format!("{name}-actual.png")), actual).unwrap();
        png::write_png(&dir.join(format!("{name}-diff.png")), &c.diff).unwrap();
        panic!(
            "{name}: {:.3}% of pixels differ by more than {PIXEL_TOLERANCE}/255 (max {}), allowed {:.1}%; \
             actual and diff images in {}",
            c.failing_fraction * 100.0,
            c.max_diff,
            MAX_FAILING_FRACTION * 100.0,
            dir.display()
        );
    }
}
