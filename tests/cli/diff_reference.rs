//! The diff metrics against the tools their names promise, on the pairs of
//! `tests/assets/diff-reference/pairs.py` (remade here with the same integer arithmetic, and
//! checked byte for byte through their hashes), whose figures `reference.py` computed once
//! with scikit-image, VTK and flip-evaluator (`reference.json` names the versions):
//! - `ssim` within 1e-3 of scikit-image's structural_similarity (Gaussian, σ 1.5);
//! - `vtk-ssim`'s tight and loose errors within 1e-3 of VTK's vtkImageSSIM in Lab;
//! - `flip`'s mean within 2e-4 of flip-evaluator (LDR, 67 ppd);
//! - `abs`'s RMSE, PSNR, max and failing fraction within 1e-9 of f64 on the 8-bit values.

use crate::common;

use image::RgbImage;
use serde_json::Value;

const W: u32 = 128;
const H: u32 = 96;

fn tri(t: i64) -> i64 {
    ((t.rem_euclid(512)) - 256).abs()
}

fn base() -> RgbImage {
    RgbImage::from_fn(W, H, |x, y| {
        let (x, y) = (x as i64, y as i64);
        image::Rgb([0, 1, 2].map(|c| ((tri(x * 5 + 40 * c) + tri(y * 7 + 3 * x + 60 * c)) / 2).clamp(0, 255) as u8))
    })
}

fn map(img: &RgbImage, f: impl Fn(u32, u32, usize, i64) -> i64) -> RgbImage {
    RgbImage::from_fn(W, H, |x, y| {
        let p = img.get_pixel(x, y);
        image::Rgb([0, 1, 2].map(|c| f(x, y, c, p[c] as i64).clamp(0, 255) as u8))
    })
}

fn noisy(img: &RgbImage, seed: u32, amplitude: i64) -> RgbImage {
    let mut s = seed;
    let n: Vec<i64> = (0..img.as_raw().len())
        .map(|_| {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 24) as i64
        })
        .collect();
    map(img, |x, y, c, v| v + n[((y * W + x) * 3) as usize + c] % (2 * amplitude + 1) - amplitude)
}

fn box_blur(img: &RgbImage) -> RgbImage {
    map(img, |x, y, c, _| {
        let mut s = 0;
        for dy in -1..=1i64 {
            for dx in -1..=1i64 {
                let (u, v) = ((x as i64 + dx).clamp(0, W as i64 - 1), (y as i64 + dy).clamp(0, H as i64 - 1));
                s += img.get_pixel(u as u32, v as u32)[c] as i64;
            }
        }
        (s + 4) / 9
    })
}

fn pairs() -> Vec<(&'static str, RgbImage, RgbImage)> {
    let b = base();
    let shifted = map(&b, |x, y, c, _| b.get_pixel((x as i64 - 2).clamp(0, W as i64 - 1) as u32, y)[c] as i64);
    let square = map(&b, |x, y, _, v| if (60..80).contains(&x) && (30..50).contains(&y) { 255 } else { v });
    vec![
        ("identical", b.clone(), b.clone()),
        ("noise", b.clone(), noisy(&b, 12345, 20)),
        ("blur", b.clone(), box_blur(&box_blur(&b))),
        ("shift", b.clone(), shifted),
        ("square", b.clone(), square),
        ("brighter", b.clone(), map(&b, |_, _, _, v| v + 10)),
    ]
}

fn fnv1a(img: &RgbImage) -> u64 {
    img.as_raw().iter().fold(0x811C9DC5u32, |h, &b| (h ^ b as u32).wrapping_mul(0x01000193)) as u64
}

fn reference() -> Value {
    serde_json::from_str(&std::fs::read_to_string(common::asset("diff-reference/reference.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn every_metric_agrees_with_its_reference_tool() {
    let reference = reference();
    for (name, a, b) in pairs() {
        let r = &reference["pairs"][name];
        assert_eq!([fnv1a(&a), fnv1a(&b)], [r["fnv1a"][0].as_u64().unwrap(), r["fnv1a"][1].as_u64().unwrap()], "{name}: the pair is not the one reference.py measured");
        let (ssim, _) = ashlar_diff::ssim(&a, &b);
        let want = num(&r["ssim"]);
        assert!((ssim.ssim - want).abs() <= 1e-3, "{name}: ssim {} against scikit-image {want}", ssim.ssim);
        let (v, _) = ashlar_diff::vtk_ssim(&a, &b);
        let (tight, loose) = (num(&r["vtk_ssim"]["tight"]), num(&r["vtk_ssim"]["loose"]));
        assert!((v.tight - tight).abs() <= 1e-3 && (v.loose - loose).abs() <= 1e-3, "{name}: vtk-ssim {} / {} against VTK {tight} / {loose}", v.tight, v.loose);
        let (flip, _) = ashlar_diff::flip(&a, &b, ashlar_diff::defaults::PPD, &[]);
        let want = num(&r["flip_mean"]);
        assert!((flip.mean - want).abs() <= 2e-4, "{name}: flip {} against flip-evaluator {want}", flip.mean);
        let (abs, _) = ashlar_diff::abs(&a, &b, ashlar_diff::defaults::PIXEL_TOLERANCE);
        let ra = &r["abs"];
        for (what, got, want) in [("max", abs.max, num(&ra["max"])), ("rmse", abs.rmse, num(&ra["rmse"])), ("failing_fraction", abs.failing_fraction, num(&ra["failing_fraction"]))] {
            assert!((got - want).abs() <= 1e-9, "{name}: abs {what} {got} against {want}");
        }
        match (abs.psnr, ra["psnr"].as_f64()) {
            (Some(got), Some(want)) => assert!((got - want).abs() <= 1e-9, "{name}: psnr {got} against {want}"),
            (None, None) => {}
            (got, want) => panic!("{name}: psnr {got:?} against {want:?}"),
        }
        eprintln!(
            "{name}: |Δ| ssim {:.1e}, vtk tight {:.1e} loose {:.1e}, flip {:.1e}, rmse {:.1e}",
            (ssim.ssim - num(&r["ssim"])).abs(),
            (v.tight - tight).abs(),
            (v.loose - loose).abs(),
            (flip.mean - num(&r["flip_mean"])).abs(),
            (abs.rmse - num(&ra["rmse"])).abs()
        );
    }
}

#[test]
fn the_cli_reports_vtk_ssim_and_refuses_what_it_cannot_measure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = pairs();
    let (_, a, b) = p.iter().find(|p| p.0 == "square").unwrap();
    a.save(d.join("a.png")).unwrap();
    b.save(d.join("b.png")).unwrap();
    let o = common::ashlar(d, &["diff", "a.png", "b.png", "--metric", "vtk-ssim", "--json"]);
    let json: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)));
    let tight = num(&reference()["pairs"]["square"]["vtk_ssim"]["tight"]);
    assert!((num(&json["value"]) - tight).abs() <= 1e-3, "{json}");
    assert_eq!(json["threshold"], 0.04);
    // 0.0456 > 0.04: f3d would fail the white square, and so does vtk-ssim.
    assert_eq!(o.status.code(), Some(1), "{json}");
    assert!(json["figures"]["vtk-ssim"]["loose"].is_number(), "{json}");
    // Smaller than the window or the patch: exit 2 with the size.
    let tiny = RgbImage::new(12, 40);
    tiny.save(d.join("t.png")).unwrap();
    for (metric, least) in [("vtk-ssim", "13"), ("ssim", "11")] {
        let small = if metric == "ssim" { RgbImage::new(10, 40) } else { tiny.clone() };
        small.save(d.join("t.png")).unwrap();
        let o = common::ashlar(d, &["diff", "t.png", "t.png", "--metric", metric]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{metric}: {err}");
        assert!(err.contains(&format!("{}x40", small.width())) && err.contains(least), "{metric}: {err}");
    }
    // An unknown metric: exit 2, listing the real ones.
    let o = common::ashlar(d, &["diff", "a.png", "b.png", "--metric", "psnr"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for m in ["flip", "ssim", "vtk-ssim", "abs", "fuzzy"] {
        assert!(err.contains(m), "{m} in {err}");
    }
}
