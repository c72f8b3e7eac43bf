//! `ashlar diff`, `ashlar_diff` and `render --reference`: metrics, exit codes, outputs.

use crate::common;

use std::path::Path;

use ashlar_diff::{compare, DiffOptions, Metric};
use image::{Rgb, RgbImage};

use common::ashlar;

fn opts(metric: Metric) -> DiffOptions {
    DiffOptions { metric, ..Default::default() }
}

/// A smooth test picture with an edge, so every metric has something to see.
fn picture(edge_at: u32) -> RgbImage {
    RgbImage::from_fn(64, 48, |x, y| {
        if x < edge_at { Rgb([(x * 3) as u8, (y * 4) as u8, 40]) } else { Rgb([230, 220, (y * 2) as u8]) }
    })
}

#[test]
fn identical_images_are_zero_and_pass() {
    let a = picture(30);
    for m in [Metric::Flip, Metric::Ssim, Metric::Abs, Metric::Fuzzy] {
        let r = compare(&a, &a, &opts(m)).unwrap();
        assert!(r.passed, "{m:?}");
        assert!(r.value.abs() < 1e-9, "{m:?}: {}", r.value);
    }
}

#[test]
fn one_pixel_change_is_tiny_for_flip_and_caught_by_abs_max() {
    let a = RgbImage::from_fn(256, 192, |x, y| Rgb([(x / 2) as u8, (y / 2) as u8, 90]));
    let mut b = a.clone();
    b.put_pixel(10, 10, Rgb([255, 0, 255]));
    let flip = compare(&a, &b, &opts(Metric::Flip)).unwrap();
    let mean = flip.figures.flip.as_ref().unwrap().mean;
    assert!(mean > 0.0 && mean < 1e-3, "FLIP mean {mean}");
    assert!(flip.passed);
    let abs = compare(&a, &b, &DiffOptions { metric: Metric::Abs, threshold: Some(5.0 / 255.0), ..Default::default() }).unwrap();
    assert!(!abs.passed, "abs max catches it");
    assert!(abs.figures.abs.as_ref().unwrap().max > 0.9);
}

#[test]
fn a_shifted_edge_passes_fuzzy_and_fails_abs() {
    let (a, b) = (picture(30), picture(31));
    assert!(!compare(&a, &b, &opts(Metric::Abs)).unwrap().passed);
    assert!(compare(&a, &b, &opts(Metric::Fuzzy)).unwrap().passed);
}

fn save(dir: &Path, name: &str, img: &RgbImage) -> String {
    img.save(dir.join(name)).unwrap();
    name.to_string()
}

#[test]
fn unusable_inputs_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let a = save(dir.path(), "a.png", &picture(30));
    let small = save(dir.path(), "small.png", &RgbImage::new(8, 8));
    std::fs::write(dir.path().join("corrupt.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    for other in [small.as_str(), "corrupt.png", "missing.png"] {
        let o = ashlar(dir.path(), &["diff", &a, other]);
        assert_eq!(o.status.code(), Some(2), "{other}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let o = ashlar(dir.path(), &["diff", &a, &small, "--resize", "--metric", "abs"]);
    assert_eq!(o.status.code(), Some(1), "resized, compared, different");
    let o = ashlar(dir.path(), &["diff", &a, &a]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("PASS"));
}

#[test]
fn sixteen_bit_grey_and_alpha_inputs() {
    let dir = tempfile::tempdir().unwrap();
    // 16-bit grey and its 8-bit RGB equivalent compare equal.
    let g16 = image::ImageBuffer::<image::Luma<u16>, _>::from_fn(16, 16, |x, _| image::Luma([(x * 4096) as u16]));
    g16.save(dir.path().join("g16.png")).unwrap();
    let rgb8 = RgbImage::from_fn(16, 16, |x, _| {
        let v = ((x * 4096) as f64 / 65535.0 * 255.0).round() as u8;
        Rgb([v, v, v])
    });
    rgb8.save(dir.path().join("rgb8.png")).unwrap();
    let o = ashlar(dir.path(), &["diff", "g16.png", "rgb8.png", "--metric", "abs", "--threshold", "0.0"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    // Half-transparent white over the default black background is mid grey.
    image::RgbaImage::from_pixel(8, 8, image::Rgba([255, 255, 255, 128])).save(dir.path().join("alpha.png")).unwrap();
    RgbImage::from_pixel(8, 8, Rgb([128, 128, 128])).save(dir.path().join("grey.png")).unwrap();
    let o = ashlar(dir.path(), &["diff", "alpha.png", "grey.png", "--metric", "abs", "--threshold", "0.0"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let o = ashlar(dir.path(), &["diff", "alpha.png", "grey.png", "--metric", "abs", "--background", "255,255,255"]);
    assert_eq!(o.status.code(), Some(1), "over white it is white, not grey");
}

#[test]
fn json_schema_diff_image_and_triptych() {
    let dir = tempfile::tempdir().unwrap();
    save(dir.path(), "a.png", &picture(30));
    save(dir.path(), "b.png", &picture(33));
    let o = ashlar(dir.path(), &["diff", "a.png", "b.png", "--json", "--percentile", "99:0.5", "--diff-image", "d.png", "--triptych", "t.png"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["metric", "value", "threshold", "passed", "verdict", "width", "height", "checks", "figures", "expected", "actual"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(64), Some(48)));
    let flip = &v["figures"]["flip"];
    for key in ["mean", "p50", "p95", "p99"] {
        assert!(flip[key].is_number(), "figures.flip.{key}: {v}");
    }
    assert!(v["checks"].as_array().unwrap().iter().any(|c| c["name"] == "p99"));
    assert_eq!(o.status.code(), Some(if v["passed"].as_bool().unwrap() { 0 } else { 1 }));
    assert_eq!(image::image_dimensions(dir.path().join("d.png")).unwrap(), (64, 48));
    assert_eq!(image::image_dimensions(dir.path().join("t.png")).unwrap(), (3 * 64, 48));
}

/// The row of `name` in the report: its class and its place among the rows.
fn row(html: &str, name: &str) -> (String, usize) {
    let rows: Vec<&str> = html.split("<tr class=\"").skip(1).collect();
    let (i, r) = rows.iter().enumerate().find(|(_, r)| r.contains(&format!("<td>{name}</td>"))).unwrap_or_else(|| panic!("no row for {name}"));
    (r[..r.find('"').unwrap()].to_string(), i)
}

#[test]
fn batch_mode_reports_worst_verdict_and_html() {
    let dir = tempfile::tempdir().unwrap();
    let (e, a) = (dir.path().join("expected"), dir.path().join("actual"));
    std::fs::create_dir_all(&e).unwrap();
    std::fs::create_dir_all(&a).unwrap();
    picture(30).save(e.join("same.png")).unwrap();
    picture(30).save(a.join("same.png")).unwrap();
    picture(30).save(e.join("moved.png")).unwrap();
    RgbImage::from_pixel(64, 48, Rgb([255, 0, 0])).save(a.join("moved.png")).unwrap();
    // A milder failure, sorted after the red one whatever its name.
    picture(30).save(e.join("a-slightly.png")).unwrap();
    picture(45).save(a.join("a-slightly.png")).unwrap();
    let o = ashlar(dir.path(), &["diff", "--dir", "expected", "actual", "--report", "report.html"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(String::from_utf8_lossy(&o.stderr).contains("2 failed, 1 passed, 0 unusable of 3"));
    // The page is checked here by parsing it; tests/browser.rs opens it in Chromium.
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(html.contains("2 failed</b>, <span class=\"passed\">1 passed</span>, <span class=\"unusable\">0 unusable</span>"), "summary at the top");
    assert!(html.contains("id=\"failures-only\""), "the toggle");
    assert_eq!(html.matches("<tr class=").count(), 3, "three rows");
    assert_eq!(row(&html, "moved.png"), ("fail".into(), 0), "the furthest over first");
    assert_eq!(row(&html, "a-slightly.png"), ("fail".into(), 1));
    assert_eq!(row(&html, "same.png"), ("pass".into(), 2));
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 9, "three thumbnails a row, inlined");
    assert!(!html.contains("src=\"http"), "self-contained");
    // Each thumbnail links to its full-size image, written beside the report.
    for k in ["expected", "diff", "actual"] {
        let rel = format!("report-images/moved.png.{k}.png");
        assert!(html.contains(&format!("href=\"{rel}\"")), "{k} link");
        assert_eq!(image::image_dimensions(dir.path().join(&rel)).unwrap(), (64, 48), "{rel}");
    }
    // A missing counterpart makes the run unusable (2), the worst verdict.
    picture(30).save(e.join("only-expected.png")).unwrap();
    let o = ashlar(dir.path(), &["diff", "--dir", "expected", "actual", "--report", "report.json", "--junit", "junit.xml"]);
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap()).unwrap();
    assert_eq!(v["exit_code"], 2);
    assert_eq!(v["summary"], serde_json::json!({ "passed": 1, "failed": 2, "unusable": 1, "total": 4 }));
    let names: Vec<&str> = v["images"].as_array().unwrap().iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["moved.png", "a-slightly.png", "only-expected.png", "same.png"], "the page's order");
    assert!(v["images"][0]["overshoot"].as_f64().unwrap() > v["images"][1]["overshoot"].as_f64().unwrap());
    assert_eq!(v["images"][0]["images"]["diff"], "report-images/moved.png.diff.png");
    // JUnit: the elements its schema requires, a failure with the figures, an error for unusable.
    let xml = std::fs::read_to_string(dir.path().join("junit.xml")).unwrap();
    assert!(xml.starts_with("<?xml version=\"1.0\""));
    assert!(xml.contains("<testsuites ") && xml.contains("<testsuite name=\"ashlar diff\" tests=\"4\" failures=\"2\" errors=\"1\""), "{xml}");
    assert_eq!(xml.matches("<testcase classname=\"ashlar.diff\" name=").count(), 4, "{xml}");
    assert_eq!(xml.matches("<failure type=").count(), 2, "{xml}");
    assert!(xml.contains("message=\"mean ") && xml.contains("(limit 0.01)"), "the figures: {xml}");
    assert_eq!(xml.matches("<error type=\"unusable\" message=").count(), 1, "{xml}");
    assert!(xml.contains("only-expected.png") && xml.trim_end().ends_with("</testsuites>"), "{xml}");
    // A corrupt image is unusable for its row only: the rest are still compared.
    std::fs::write(e.join("corrupt.png"), b"\x89PNG\r\n\x1a\nbroken").unwrap();
    std::fs::write(a.join("corrupt.png"), b"\x89PNG\r\n\x1a\nbroken").unwrap();
    let o = ashlar(dir.path(), &["diff", "--dir", "expected", "actual", "--report", "report.html"]);
    assert_eq!(o.status.code(), Some(2));
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert_eq!(row(&html, "corrupt.png").0, "unusable");
    assert_eq!(row(&html, "same.png").0, "pass");
}

#[test]
fn render_reference_create_pass_fail_bless() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let size = ["--size", "64x64"];
    // Create: a missing reference is written from this render, exit 1.
    let o = ashlar(d, &["render", "-o", "out.png", size[0], size[1], "--reference", "ref.png"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("created"));
    assert!(d.join("ref.png").exists() && d.join("out.png").exists());
    // Pass: the same render matches.
    let o = ashlar(d, &["render", "-o", "out.png", size[0], size[1], "--reference", "ref.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // Fail: a different reference; the diff image lands beside OUT.
    RgbImage::from_pixel(64, 64, Rgb([0, 255, 0])).save(d.join("ref.png")).unwrap();
    let o = ashlar(d, &["render", "-o", "out.png", size[0], size[1], "--reference", "ref.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(d.join("out-diff.png").exists());
    // Bless: rewrite the reference and pass; then it passes without --bless.
    let o = ashlar(d, &["render", "-o", "out.png", size[0], size[1], "--reference", "ref.png", "--bless"]);
    assert_eq!(o.status.code(), Some(0));
    let o = ashlar(d, &["render", "-o", "out.png", size[0], size[1], "--reference", "ref.png", "--metric", "abs"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn jpeg_inputs_compare() {
    let dir = tempfile::tempdir().unwrap();
    let a = picture(30);
    a.save(dir.path().join("a.png")).unwrap();
    let mut jpg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpg, 95).encode_image(&a).unwrap();
    std::fs::write(dir.path().join("a.jpg"), jpg).unwrap();
    // JPEG is lossy: it decodes and compares (exit 0 or 1, never 2), close but not equal.
    let o = ashlar(dir.path(), &["diff", "a.png", "a.jpg", "--json"]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mean = v["value"].as_f64().unwrap();
    assert!(mean > 0.0 && mean < 0.1, "{v}");
}
