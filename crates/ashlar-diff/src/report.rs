//! What a folder comparison writes, in `batch.rs`'s order (failures first):
//! - one self-contained HTML page: the counts at the top, a "failures only" toggle, and a row per
//!   image with its figures and small expected / diff / actual thumbnails (inlined), each a link
//!   to the full-size image written next to the report;
//! - JSON with a `summary` object and the same rows (schema: `docs/diff-report.md`);
//! - JUnit XML, one `testcase` per image, a `failure` holding the figures for a fail and an
//!   `error` for unusable input, which GitLab, Jenkins and GitHub's test-report actions show.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use image::RgbImage;

use super::batch::{summary, Entry};
use super::output::{json, png_bytes};

/// The widest thumbnail in the HTML page, in pixels.
const THUMB: u32 = 240;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A file-name-safe stem for an entry's images, one to one: ASCII letters, digits, `-` and
/// `.` stay, every other byte (`_` included) becomes `_` and two hex digits, so `a b.png`,
/// `a_b.png` and `a+b.png` keep three different stems.
fn stem(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        match b {
            b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'-' | b'.' => out.push(b as char),
            _ => out.push_str(&format!("_{b:02x}")),
        }
    }
    out
}

/// The folder the full-size images go in, beside `report`: `<report stem>-images`.
pub fn images_dir(report: &Path) -> PathBuf {
    let s = report.file_stem().map_or("report".into(), |s| s.to_string_lossy().into_owned());
    report.with_file_name(format!("{s}-images"))
}

/// The three full-size images of entry `name`, relative to the report's folder:
/// (expected, diff, actual).
fn relative(report: &Path, name: &str) -> [String; 3] {
    let dir = images_dir(report).file_name().map(|d| d.to_string_lossy().into_owned()).unwrap_or_default();
    let s = stem(name);
    ["expected", "diff", "actual"].map(|k| format!("{dir}/{s}.{k}.png"))
}

/// Stages one entry's expected, diff and actual image, full size, into [`images_dir`], as
/// the folder comparison hands them over.
pub fn stage_images(outputs: &mut ashlar_files::Outputs, report: &Path, name: &str, imgs: [&RgbImage; 3]) -> Result<(), ashlar_files::OutputError> {
    let dir = images_dir(report);
    outputs.create_dir(&dir)?;
    for (img, rel) in imgs.iter().zip(relative(report, name)) {
        let file = Path::new(&rel).file_name().expect("a file name");
        let path = dir.join(file);
        let png = png_bytes(img).map_err(|source| ashlar_files::OutputError::Io { path: path.clone(), source })?;
        outputs.stage(&path, &png)?;
    }
    Ok(())
}

/// A small copy of `img`, as a base64 PNG for the page.
pub(super) fn thumbnail(img: &RgbImage) -> String {
    let small = if img.width() > THUMB {
        let h = ((img.height() as u64 * THUMB as u64) / img.width() as u64).max(1) as u32;
        image::imageops::resize(img, THUMB, h, image::imageops::FilterType::Triangle)
    } else {
        img.clone()
    };
    png_bytes(&small).map(|b| base64::engine::general_purpose::STANDARD.encode(b)).unwrap_or_default()
}

/// The HTML page for `entries`, whose full-size images [`stage_images`] puts beside `report`.
pub fn html_report(entries: &[Entry], report: &Path) -> String {
    let s = summary(entries);
    let mut rows = String::new();
    for e in entries {
        let (verdict, figures) = match &e.result {
            Ok(r) => (
                if r.passed { "pass" } else { "fail" },
                r.checks.iter().map(|c| format!("{} {:.6} ≤ {} {}", c.name, c.value, c.limit, if c.passed { "✓" } else { "✗" })).collect::<Vec<_>>().join("<br>"),
            ),
            Err(err) => ("unusable", escape(&err.to_string())),
        };
        let thumbs = e
            .thumbs
            .as_ref()
            .map(|thumbs| {
                thumbs
                    .iter()
                    .zip(relative(report, &e.name))
                    .zip(["expected", "diff", "actual"])
                    .map(|((b64, href), what)| format!("<a href=\"{}\"><img alt=\"{what}\" title=\"{what}: full size\" src=\"data:image/png;base64,{b64}\"></a>", escape(&href)))
                    .collect::<String>()
            })
            .unwrap_or_default();
        rows.push_str(&format!(
            "<tr class=\"{verdict}\" data-overshoot=\"{:.6}\"><td>{}</td><td>{figures}</td><td class=\"verdict\">{}</td><td>{thumbs}</td></tr>\n",
            e.overshoot().min(1e300),
            escape(&e.name),
            verdict.to_uppercase()
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ashlar diff report</title><style>\
         body{{font-family:sans-serif}}td{{padding:4px 8px;vertical-align:top;border-bottom:1px solid #ccc}}\
         img{{max-width:{THUMB}px;margin-right:4px;image-rendering:pixelated}}.fail .verdict{{color:#b00}}.pass .verdict{{color:#070}}\
         .unusable .verdict{{color:#a60}}body.failures-only tr.pass{{display:none}}#summary{{font-size:120%}}</style></head><body>\n\
         <h1>ashlar diff</h1>\n<p id=\"summary\"><b class=\"failed\">{} failed</b>, <span class=\"passed\">{} passed</span>, \
         <span class=\"unusable\">{} unusable</span> of {}</p>\n\
         <p><label><input type=\"checkbox\" id=\"failures-only\"> failures only</label></p>\n\
         <script>document.getElementById('failures-only').addEventListener('change',function(e){{document.body.classList.toggle('failures-only',e.target.checked);}});</script>\n\
         <table>\n<tr><th>image</th><th>figures</th><th>verdict</th><th>expected, diff, actual (each links to full size)</th></tr>\n{rows}</table>\n</body></html>\n",
        s.failed, s.passed, s.unusable, s.total
    )
}

/// The JSON report: `summary`, the folders, the worst exit code and one row per image in the
/// page's order (`docs/diff-report.md` has the schema).
pub fn json_report(entries: &[Entry], expected: &Path, actual: &Path, report: Option<&Path>) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = entries
        .iter()
        .map(|e| {
            let mut v = match &e.result {
                Ok(r) => json(r, &expected.join(&e.name), &actual.join(&e.name)),
                Err(err) => serde_json::json!({ "verdict": "unusable", "error": err.to_string() }),
            };
            v["name"] = e.name.clone().into();
            v["overshoot"] = serde_json::json!(if e.overshoot().is_finite() { Some(e.overshoot()) } else { None });
            if let (Some(report), Some(_)) = (report, &e.thumbs) {
                let [ex, d, ac] = relative(report, &e.name);
                v["images"] = serde_json::json!({ "expected": ex, "diff": d, "actual": ac });
            }
            v
        })
        .collect();
    let worst = entries.iter().map(Entry::code).max().unwrap_or(0);
    serde_json::json!({
        "summary": summary(entries),
        "expected_dir": expected.display().to_string(),
        "actual_dir": actual.display().to_string(),
        "exit_code": worst,
        "images": rows,
    })
}

/// JUnit XML: a `testsuite` named `ashlar diff` with one `testcase` per image.
pub fn junit(entries: &[Entry]) -> String {
    let s = summary(entries);
    let mut cases = String::new();
    for e in entries {
        let name = escape(&e.name);
        match &e.result {
            Ok(r) if r.passed => cases.push_str(&format!("    <testcase classname=\"ashlar.diff\" name=\"{name}\"/>\n")),
            Ok(r) => {
                let over: Vec<String> = r.checks.iter().filter(|c| !c.passed).map(|c| format!("{} {:.6} > {}", c.name, c.value, c.limit)).collect();
                let all: Vec<String> = r.checks.iter().map(|c| format!("{} = {:.6} (limit {})", c.name, c.value, c.limit)).collect();
                cases.push_str(&format!(
                    "    <testcase classname=\"ashlar.diff\" name=\"{name}\">\n      <failure type=\"{}\" message=\"{}\">{}</failure>\n    </testcase>\n",
                    escape(r.metric.name()),
                    escape(&over.join(", ")),
                    escape(&all.join("\n"))
                ));
            }
            Err(err) => cases.push_str(&format!(
                "    <testcase classname=\"ashlar.diff\" name=\"{name}\">\n      <error type=\"unusable\" message=\"{}\"/>\n    </testcase>\n",
                escape(&err.to_string())
            )),
        }
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"ashlar diff\" tests=\"{t}\" failures=\"{f}\" errors=\"{u}\">\n  \
         <testsuite name=\"ashlar diff\" tests=\"{t}\" failures=\"{f}\" errors=\"{u}\" skipped=\"0\">\n{cases}  </testsuite>\n</testsuites>\n",
        t = s.total,
        f = s.failed,
        u = s.unusable
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_names_are_one_to_one() {
        let names = ["a b.png", "a_b.png", "a+b.png", "a_20b.png", "a\u{e9}.png"];
        let stems: std::collections::HashSet<String> = names.iter().map(|n| stem(n)).collect();
        assert_eq!(stems.len(), names.len(), "{stems:?}");
        assert_eq!(stem("golden-1.png"), "golden-1.png");
    }
}
