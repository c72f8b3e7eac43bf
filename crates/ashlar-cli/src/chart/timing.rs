//! Repeated timings, so a chart shows noise as whiskers and not as signal.
//!
//! Every timing is taken at least [`SWEEPS`] times, interleaved between the methods: sample k
//! of every method comes from sweep k, so a slow moment of a shared machine falls on all of
//! them alike, and each sweep's ratios are against the baseline measured in that sweep.
//! Points are charted at the median, with min–max whiskers. Configurations of one method whose
//! images are the same (errors equal to the last bit against the same reference) are one
//! point, labelled with every name, their samples pooled: a parameter that changes nothing is
//! not two points. Different methods stay apart even when their outputs agree: their work
//! differs.

use serde::{Deserialize, Serialize};

use super::{Family, Point, Progress};
use crate::{Error, Result};

/// Sweeps of a full run; `--quick` runs two.
pub const SWEEPS: usize = 5;

/// Sweeps for a run.
pub fn sweeps(quick: bool) -> usize {
    if quick { 2 } else { SWEEPS }
}

/// A point's time samples, one a sweep (pooled where points were collapsed).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Spread {
    /// Milliseconds.
    pub ms: Vec<f64>,
    /// Over the baseline of the same sweep.
    pub ratio: Vec<f64>,
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

impl Spread {
    /// Median milliseconds.
    pub fn median(&self) -> f64 {
        median(&self.ms)
    }

    /// Median ratio.
    pub fn median_ratio(&self) -> f64 {
        median(&self.ratio)
    }

    /// (min, max) of `v`, or (`or`, `or`) when empty.
    fn range(v: &[f64], or: f64) -> (f64, f64) {
        match v.is_empty() {
            true => (or, or),
            false => v.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x))),
        }
    }

    /// (min, max) milliseconds.
    pub fn ms_range(&self, or: f64) -> (f64, f64) {
        Self::range(&self.ms, or)
    }

    /// (min, max) ratio.
    pub fn ratio_range(&self, or: f64) -> (f64, f64) {
        Self::range(&self.ratio, or)
    }
}

/// Runs `job(i)` for each of `count` configurations, `reps` timed rounds after an untimed one
/// (pipelines compile and lavapipe JITs on first use), round-robin; the ratios are against
/// configuration 0 of the same round.
pub(crate) fn interleaved(reps: usize, count: usize, progress: &Progress, family: &str, mut job: impl FnMut(usize) -> Result<f64>) -> Result<Vec<Spread>> {
    let mut out = vec![Spread::default(); count];
    for round in 0..=reps.max(1) {
        let times = (0..count).map(&mut job).collect::<Result<Vec<f64>>>()?;
        if round == 0 {
            continue;
        }
        let base = times.first().copied().unwrap_or(1.0).max(1e-9);
        for (s, t) in out.iter_mut().zip(&times) {
            s.ms.push(*t);
            s.ratio.push(t / base);
        }
        progress.step(family, &format!("timing round {round}"));
    }
    Ok(out)
}

/// One family from `sweeps` runs of it: each point's samples from every sweep, charted at
/// their medians. The sweeps must measure the same points with the same errors (the renders
/// are deterministic; a difference is reported, not averaged away).
pub fn merge(mut sweeps: Vec<Family>) -> Result<Family> {
    let mut first = sweeps.remove(0);
    for p in &mut first.points {
        // A point that repeated its own timing (interleaved rounds) keeps its samples.
        if p.spread.ms.is_empty() {
            p.spread = Spread { ms: vec![p.time_ms], ratio: vec![p.ratio] };
        }
    }
    for (k, s) in sweeps.iter().enumerate() {
        if s.points.len() != first.points.len() {
            return Err(Error::Usage(format!("chart {}: sweep {} measured {} points, the first {}", first.name, k + 2, s.points.len(), first.points.len())));
        }
        for (p, q) in first.points.iter_mut().zip(&s.points) {
            if p.method != q.method || p.params != q.params || p.flip.to_bits() != q.flip.to_bits() || p.rmse.to_bits() != q.rmse.to_bits() {
                return Err(Error::Usage(format!(
                    "chart {}: sweep {} of {} {} gave FLIP {} RMSE {}, the first {} {}: the render is not deterministic",
                    first.name,
                    k + 2,
                    p.method,
                    p.params,
                    q.flip,
                    q.rmse,
                    p.flip,
                    p.rmse
                )));
            }
            p.spread.ms.push(q.time_ms);
            p.spread.ratio.push(q.ratio);
        }
    }
    for p in &mut first.points {
        p.time_ms = p.spread.median();
        p.ratio = p.spread.median_ratio();
    }
    first.points = collapse(std::mem::take(&mut first.points));
    Ok(first)
}

/// The parameters that, joined, name a point's subject when it has no `params.subject`.
pub const SUBJECT_KEYS: [&str; 5] = ["scene", "shape", "terrain", "image", "size"];

/// The subject a point belongs to, what its error is measured on: `params.subject`, else the
/// parameters that name a scene or reference (`scene`, `shape`, `terrain`, `image` and `size`;
/// `dims` alone as `2D`/`3D`) joined; empty when the family has one subject.
pub fn subject_of(p: &Point) -> String {
    if let Some(s) = p.params.get("subject").and_then(|s| s.as_str()) {
        return s.to_string();
    }
    // `dims` says the size's shape already (noise: 512² in 2D, 64³ in 3D).
    if let Some(d) = p.params.get("dims") {
        return format!("{d}D");
    }
    let named: Vec<String> = SUBJECT_KEYS
        .iter()
        .filter_map(|k| p.params.get(*k).map(|v| v.to_string().trim_matches('"').to_string()))
        .collect();
    named.join(" ")
}

/// Points of one method and subject whose errors are equal to the last bit are one point: the first's,
/// labelled with all their labels, its samples pooled with theirs.
pub fn collapse(points: Vec<Point>) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    for p in points {
        let same = out
            .iter_mut()
            .find(|q| q.method == p.method && subject_of(q) == subject_of(&p) && q.flip.to_bits() == p.flip.to_bits() && q.rmse.to_bits() == p.rmse.to_bits());
        match same {
            Some(q) => {
                let names = q.params.get("same_image_as").and_then(|v| v.as_array()).cloned().unwrap_or_default();
                let mut names = names;
                names.push(serde_json::Value::String(super::plot::label_of(&p)));
                q.params["same_image_as"] = serde_json::Value::Array(names);
                q.spread.ms.extend(&p.spread.ms);
                q.spread.ratio.extend(&p.spread.ratio);
                q.time_ms = q.spread.median();
                q.ratio = q.spread.median_ratio();
            }
            None => out.push(p),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn point(method: &str, flip: f64, ms: f64) -> Point {
        Point { method: method.into(), params: json!({}), time_ms: ms, ratio: ms, flip, rmse: flip, spread: Spread::default(), extra: json!({}) }
    }

    fn family(points: Vec<Point>) -> Family {
        Family { name: "t".into(), title: String::new(), note: String::new(), reference: String::new(), baseline: String::new(), device: String::new(), quick: true, points, measurements: json!({}), conclusions: Vec::new() }
    }

    #[test]
    fn sweeps_merge_to_medians_with_their_range_and_identical_images_collapse() {
        let sweeps = [1.0, 3.0, 2.0].map(|t| family(vec![point("A", 0.1, t), point("A", 0.1, 10.0 * t), point("B", 0.1, t), point("C", 0.2, t)])).to_vec();
        let f = merge(sweeps).unwrap();
        assert_eq!(f.points.len(), 3, "the two A made the same image; B is another method");
        let a = &f.points[0];
        assert_eq!(a.spread.ms, [1.0, 3.0, 2.0, 10.0, 30.0, 20.0]);
        assert_eq!(a.time_ms, 6.5, "the median of 1, 2, 3, 10, 20, 30");
        assert_eq!(a.params["same_image_as"], json!(["A"]));
        assert_eq!((f.points[2].time_ms, f.points[2].spread.ms_range(0.0)), (2.0, (1.0, 3.0)));
    }

    #[test]
    fn one_sweep_keeps_the_samples_a_point_took_itself() {
        let mut p = point("A", 0.1, 2.0);
        p.spread = Spread { ms: vec![1.0, 2.0, 9.0], ratio: vec![1.0, 1.0, 1.0] };
        let f = merge(vec![family(vec![p])]).unwrap();
        assert_eq!(f.points[0].spread.ms, [1.0, 2.0, 9.0]);
    }

    #[test]
    fn a_sweep_whose_errors_differ_is_an_error_not_an_average() {
        let sweeps = vec![family(vec![point("A", 0.1, 1.0)]), family(vec![point("A", 0.11, 1.0)])];
        assert!(merge(sweeps).unwrap_err().to_string().contains("not deterministic"));
    }
}
