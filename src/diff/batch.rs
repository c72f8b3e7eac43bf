//! `ashlar diff --dir EXPECTED ACTUAL`: every same-named image, one verdict each, and a report
//! (self-contained HTML with the triptychs inlined, or JSON). The exit code is the worst verdict.

use std::path::{Path, PathBuf};

use base64::Engine as _;

use super::output::{json, png_bytes, triptych};
use super::{compare, load, DiffError, DiffOptions, Report};

/// One image's outcome in a folder comparison.
pub struct Entry {
    /// The file name, the same in both folders.
    pub name: String,
    /// The comparison's report, or why the pair could not be compared.
    pub result: Result<Report, DiffError>,
    /// expected | diff | actual as PNG bytes; `None` when there is no report or encoding failed.
    pub triptych_png: Option<Vec<u8>>,
}

impl Entry {
    /// 0 pass, 1 fail, 2 unusable.
    pub fn code(&self) -> i32 {
        match &self.result {
            Ok(r) if r.passed => 0,
            Ok(_) => 1,
            Err(_) => 2,
        }
    }
}

fn images(dir: &Path) -> Result<Vec<String>, DiffError> {
    let rd = std::fs::read_dir(dir).map_err(|e| DiffError::Unusable { path: dir.to_path_buf(), message: format!("cannot read folder: {e}") })?;
    let mut names: Vec<String> = rd
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            let l = n.to_ascii_lowercase();
            l.ends_with(".png") || l.ends_with(".jpg") || l.ends_with(".jpeg")
        })
        .collect();
    names.sort();
    Ok(names)
}

/// Compares every image named in either folder; one missing on a side is unusable (2).
pub fn run(expected: &Path, actual: &Path, options: &DiffOptions) -> Result<Vec<Entry>, DiffError> {
    let mut names = images(expected)?;
    names.extend(images(actual)?);
    names.sort();
    names.dedup();
    let mut out = Vec::new();
    for name in names {
        let (e, a) = (expected.join(&name), actual.join(&name));
        // Each image is decoded once, for the comparison and its triptych.
        let loaded = if !e.exists() || !a.exists() {
            let missing: PathBuf = if e.exists() { a.clone() } else { e.clone() };
            Err(DiffError::Unusable { path: missing, message: "no image of this name on this side".into() })
        } else {
            load(&e, options.background).and_then(|ei| Ok((ei, load(&a, options.background)?)))
        };
        let (result, triptych_png) = match loaded.and_then(|(ei, ai)| compare(&ei, &ai, options).map(|r| (r, ei, ai))) {
            Ok((r, ei, ai)) => {
                let png = png_bytes(&triptych(&ei, &r.diff_image, &ai)).ok();
                (Ok(r), png)
            }
            Err(err) => (Err(err), None),
        };
        out.push(Entry { name, result, triptych_png });
    }
    Ok(out)
}

/// The JSON report of a folder comparison: each image's figures or error, and the worst exit code.
pub fn json_report(entries: &[Entry], expected: &Path, actual: &Path) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = entries
        .iter()
        .map(|e| match &e.result {
            Ok(r) => {
                let mut v = json(r, &expected.join(&e.name), &actual.join(&e.name));
                v["name"] = e.name.clone().into();
                v
            }
            Err(err) => serde_json::json!({ "name": e.name, "verdict": "unusable", "error": err.to_string() }),
        })
        .collect();
    let worst = entries.iter().map(Entry::code).max().unwrap_or(0);
    serde_json::json!({ "expected_dir": expected.display().to_string(), "actual_dir": actual.display().to_string(), "exit_code": worst, "images": rows })
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// One self-contained page: a row per image with its figures, verdict and triptych.
pub fn html_report(entries: &[Entry]) -> String {
    let mut rows = String::new();
    for e in entries {
        let (verdict, figures) = match &e.result {
            Ok(r) => (
                if r.passed { "pass" } else { "fail" },
                r.checks.iter().map(|c| format!("{} {:.6} ≤ {} {}", c.name, c.value, c.limit, if c.passed { "✓" } else { "✗" })).collect::<Vec<_>>().join("<br>"),
            ),
            Err(err) => ("unusable", escape(&err.to_string())),
        };
        let img = e
            .triptych_png
            .as_ref()
            .map(|b| format!("<img alt=\"expected | diff | actual\" src=\"data:image/png;base64,{}\">", base64::engine::general_purpose::STANDARD.encode(b)))
            .unwrap_or_default();
        rows.push_str(&format!(
            "<tr class=\"{verdict}\"><td>{}</td><td>{figures}</td><td class=\"verdict\">{}</td><td>{img}</td></tr>\n",
            escape(&e.name),
            verdict.to_uppercase()
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ashlar diff report</title><style>\
         body{{font-family:sans-serif}}td{{padding:4px 8px;vertical-align:top;border-bottom:1px solid #ccc}}\
         img{{max-width:720px;image-rendering:pixelated}}.fail .verdict{{color:#b00}}.pass .verdict{{color:#070}}\
         .unusable .verdict{{color:#a60}}</style></head><body>\n<h1>ashlar diff</h1>\n<table>\n\
         <tr><th>image</th><th>figures</th><th>verdict</th><th>expected | diff | actual</th></tr>\n{rows}</table>\n</body></html>\n"
    )
}
