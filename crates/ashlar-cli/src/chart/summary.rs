//! What each chart says, computed from its points, never typed by hand: per subject the
//! Pareto front, its fastest and its most accurate method, and a conclusion line; and the
//! `index.html` that opens with a table of them and shows every chart inline (so its tooltips
//! work) with its conclusions under it.

use std::path::Path;

use super::overlay::escape;
use super::timing::{subject_of, SUBJECT_KEYS};
use super::{pareto, plot, Family, Point, FAMILIES};
use crate::Result;

/// One subject of a family: its front, fastest first.
pub struct Subject<'a> {
    /// The subject (empty: the family has one).
    pub name: String,
    /// Front points, by ascending time.
    pub front: Vec<&'a Point>,
}

/// The subjects of `f` in order of first appearance, each with its front.
pub fn subjects(f: &Family) -> Vec<Subject<'_>> {
    let mut names: Vec<String> = Vec::new();
    for p in &f.points {
        if !names.contains(&subject_of(p)) {
            names.push(subject_of(p));
        }
    }
    names
        .into_iter()
        .map(|name| {
            let pts: Vec<&Point> = f.points.iter().filter(|p| subject_of(p) == name).collect();
            let owned: Vec<Point> = pts.iter().map(|p| (*p).clone()).collect();
            Subject { name, front: pareto(&owned).into_iter().map(|i| pts[i]).collect() }
        })
        .collect()
}

/// The error's name for a point of `f` (`params.metric`; `noise` charts the largest absolute
/// error; else FLIP).
fn metric<'a>(f: &Family, p: &'a Point) -> &'a str {
    match p.params.get("metric").and_then(|m| m.as_str()) {
        Some(m) => m,
        None if f.name == "noise" => "max |error|",
        None => "FLIP",
    }
}

/// A figure for a sentence: three significant digits, tiny values in scientific notation.
fn figure(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 { format!("{v:.2e}") } else { plot::sig3(v, 6) }
}

/// The device as the conclusions name it: `lavapipe` for llvmpipe.
fn device(f: &Family) -> String {
    if f.device.contains("llvmpipe") { "lavapipe".into() } else { f.device.clone() }
}

/// A point's name in a sentence: its label, or its method and the parameters its subject
/// does not already say.
fn name_of(p: &Point) -> String {
    if let Some(a) = p.params.get("anisotropy").and_then(|a| a.as_f64()) {
        return format!("{} x{a}", p.method);
    }
    if let Some(l) = p.params.get("label").and_then(|l| l.as_str()) {
        // The label's leading words the method already says are said once.
        let method: Vec<String> = p.method.split([' ', ',']).map(str::to_lowercase).collect();
        let rest: Vec<&str> = l.split(' ').skip_while(|w| method.contains(&w.trim_matches(',').to_lowercase())).collect();
        return if rest.is_empty() { p.method.clone() } else { format!("{} {}", p.method, rest.join(" ")) };
    }
    let said = ["subject", "panel", "dims", "same_image_as", "metric", "baseline"];
    let rest: Vec<String> = p
        .params
        .as_object()
        .map(|m| m.iter().filter(|(k, _)| !said.contains(&k.as_str()) && !SUBJECT_KEYS.contains(&k.as_str())).map(|(k, v)| format!("{k}={}", v.to_string().trim_matches('"'))).collect())
        .unwrap_or_default();
    if rest.is_empty() { p.method.clone() } else { format!("{} {}", p.method, rest.join(" ")) }
}

/// One line per subject: the fastest front point, the most accurate, and what the second
/// costs over the first.
pub fn conclusions(f: &Family) -> Vec<String> {
    let dev = device(f);
    subjects(f)
        .into_iter()
        .filter_map(|s| {
            let (fast, best) = (*s.front.first()?, *s.front.last()?);
            let about = if s.name.is_empty() { String::new() } else { format!(" for {}", s.name) };
            let m = metric(f, fast);
            let e = figure;
            Some(match std::ptr::eq(fast, best) {
                true => format!("On {dev}{about}, {} is both the fastest and the most accurate: {}x the baseline's time, {m} {}.", name_of(fast), e(fast.ratio), e(fast.flip)),
                false => format!(
                    "On {dev}{about}, {} is the fastest on the front ({}x the baseline's time, {m} {}); {} is the most accurate ({}x, {m} {}): {}x the time for {} less.",
                    name_of(fast),
                    e(fast.ratio),
                    e(fast.flip),
                    name_of(best),
                    e(best.ratio),
                    e(best.flip),
                    e(best.ratio / fast.ratio.max(1e-12)),
                    e(fast.flip - best.flip),
                ),
            })
        })
        .collect()
}


/// The index of every family whose JSON is in `dir` (those just run and those an earlier run
/// left), in [`FAMILIES`] order.
pub fn write_index(dir: &Path) -> Result<()> {
    let mut families = Vec::new();
    for name in FAMILIES {
        let Ok(text) = std::fs::read_to_string(dir.join(format!("{name}.json"))) else { continue };
        match serde_json::from_str::<Family>(&text) {
            Ok(f) => families.push(f),
            Err(e) => log::warn!("{}/{name}.json does not parse ({e}); left out of the index", dir.display()),
        }
    }
    let mut html = String::from(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>ashlar: speed against accuracy</title>\n\
         <style>body{font-family:sans-serif;max-width:1640px;margin:2em auto;color:#222}svg{max-width:100%;height:auto;border:1px solid #ccc}\
         table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}\
         p.meta{color:#666;font-size:90%}ul.conclusions{background:#f4f7fb;padding:.6em 2em}</style></head><body>\n<h1>ashlar: speed against accuracy</h1>\n\
         <table id=\"summary\"><tr><th>family</th><th>subject</th><th>most accurate on the front</th><th>fastest on the front</th><th>front, fastest first</th></tr>\n",
    );
    for f in &families {
        for s in subjects(f) {
            let (Some(fast), Some(best)) = (s.front.first(), s.front.last()) else { continue };
            let front: Vec<String> = s.front.iter().map(|p| escape(&name_of(p))).collect();
            html.push_str(&format!(
                "<tr><td><a href=\"#{n}\">{n}</a></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                escape(if s.name.is_empty() { "-" } else { &s.name }),
                escape(&name_of(best)),
                escape(&name_of(fast)),
                front.join("; "),
                n = f.name
            ));
        }
    }
    html.push_str("</table>\n");
    for f in &families {
        let svg = std::fs::read_to_string(dir.join(format!("{}.svg", f.name))).unwrap_or_default();
        let svg = svg.find("<svg").map_or("", |i| &svg[i..]);
        let lines: String = conclusions(f).iter().map(|c| format!("<li>{}</li>", escape(c))).collect();
        html.push_str(&format!(
            "<section id=\"{n}\"><h2>{t}</h2>\n{svg}\n<ul class=\"conclusions\">{lines}</ul>\n<p>{note}</p>\n<p class=\"meta\">Reference: {r}. Baseline: {b}. Device: {d}. \
             <a href=\"{n}.json\">{n}.json</a>, <a href=\"{n}.svg\">{n}.svg</a>, <a href=\"{n}.png\">{n}.png</a>.</p></section>\n",
            n = f.name,
            t = escape(&f.title),
            note = escape(&f.note),
            r = escape(&f.reference),
            b = escape(&f.baseline),
            d = escape(&f.device),
        ));
    }
    html.push_str("</body></html>\n");
    super::write(&dir.join("index.html"), html.as_bytes())
}
