//! `ashlar diff --dir EXPECTED ACTUAL`: every same-named image, one verdict each, in the order
//! people act on: failures first, the furthest over their threshold at the top, then the
//! unusable, then the passes by name (`report.rs` writes them). The exit code is the worst
//! verdict.

use std::path::{Path, PathBuf};

use image::RgbImage;

use super::{compare, load_with, DiffError, DiffOptions, Report};

/// One image's outcome in a folder comparison.
pub struct Entry {
    /// The file name, the same in both folders.
    pub name: String,
    /// The comparison's report, or why the pair could not be compared.
    pub result: Result<Report, DiffError>,
    /// Thumbnails (base64 PNG) of the expected, diff and actual images, when the pair was
    /// compared. The full-size images are handed to the caller as each pair is done and not
    /// kept, so a folder of any length holds one decoded pair at a time.
    pub thumbs: Option<[String; 3]>,
}

/// What a folder comparison hands over per compared pair: its name and its expected, diff
/// and actual images, which are dropped when the call returns.
pub type PairSink<'a> = dyn FnMut(&str, [&RgbImage; 3]) -> Result<(), ashlar_files::OutputError> + 'a;

impl Entry {
    /// 0 pass, 1 fail, 2 unusable.
    pub fn code(&self) -> i32 {
        match &self.result {
            Ok(r) if r.passed => 0,
            Ok(_) => 1,
            Err(_) => 2,
        }
    }

    /// How far over its limits a failure is: the largest value / limit of its failed checks
    /// (infinite for a limit of 0); 0 for a pass or an unusable pair.
    pub fn overshoot(&self) -> f64 {
        let Ok(r) = &self.result else { return 0.0 };
        r.checks.iter().filter(|c| !c.passed).map(|c| if c.limit > 0.0 { c.value / c.limit } else { f64::INFINITY }).fold(0.0, f64::max)
    }
}

/// How many passed, failed and were unusable.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Summary {
    /// Pairs compared and within every limit.
    pub passed: usize,
    /// Pairs compared and over some limit.
    pub failed: usize,
    /// Pairs that could not be compared.
    pub unusable: usize,
    /// All pairs.
    pub total: usize,
}

/// The counts of `entries`.
pub fn summary(entries: &[Entry]) -> Summary {
    let count = |code| entries.iter().filter(|e| e.code() == code).count();
    Summary { passed: count(0), failed: count(1), unusable: count(2), total: entries.len() }
}

/// Failures first, furthest over first (name breaks ties), then unusable, then passes, each by name.
fn order(entries: &mut [Entry]) {
    let rank = |e: &Entry| match e.code() {
        1 => 0,
        2 => 1,
        _ => 2,
    };
    entries.sort_by(|a, b| rank(a).cmp(&rank(b)).then(b.overshoot().total_cmp(&a.overshoot())).then(a.name.cmp(&b.name)));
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
/// `sink` receives each compared pair's images (to write them beside a report).
pub fn run(expected: &Path, actual: &Path, options: &DiffOptions, sink: &mut PairSink) -> Result<Vec<Entry>, DiffError> {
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
            load_with(&e, options).and_then(|ei| Ok((ei, load_with(&a, options)?)))
        };
        let (result, thumbs) = match loaded {
            Ok((ei, ai)) => match compare(&ei, &ai, options) {
                Ok(mut r) => {
                    let imgs = [&ei, &r.diff_image, &ai];
                    sink(&name, imgs)?;
                    let thumbs = imgs.map(super::report::thumbnail);
                    r.diff_image = RgbImage::new(0, 0);
                    (Ok(r), Some(thumbs))
                }
                Err(e) => (Err(e), None),
            },
            Err(err) => (Err(err), None),
        };
        out.push(Entry { name, result, thumbs });
    }
    order(&mut out);
    Ok(out)
}

