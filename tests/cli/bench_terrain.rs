//! `ashlar bench terrain` on a small field: both rows are printed with positive times, memory
//! and ratios, the full grid is the unit, and LOD's split and triangle counts are there.

use crate::common;

const GRID: &str = "baseline: full grid, Terrain::grid(257, 257)";
const LOD: &str = "auto LOD: LodTree::new + select (1 px)";

/// The numbers after `label` on its row: build ms, ratio, peak MB, ratio, above-field MB,
/// ratio, triangles.
fn row(out: &str, label: &str) -> Vec<f64> {
    let line = out.lines().find(|l| l.trim_start().starts_with(label)).unwrap_or_else(|| panic!("no row `{label}` in:\n{out}"));
    let rest = &line.trim_start()[label.len()..];
    let nums: Vec<f64> = rest.split_whitespace().filter_map(|w| w.trim_end_matches('x').parse().ok()).collect();
    assert_eq!(nums.len(), 7, "row `{line}`");
    nums
}

#[test]
fn bench_terrain_prints_both_rows_with_positive_ratios() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::ashlar(dir.path(), &["bench", "terrain", "--size", "257"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("height field alone"), "{out}");
    let (grid, lod) = (row(&out, GRID), row(&out, LOD));
    for (label, r) in [(GRID, &grid), (LOD, &lod)] {
        assert!(r.iter().all(|v| v.is_finite() && *v >= 0.0), "{label}: {r:?}");
        // Time, its ratio, peak RSS and its ratio, and triangles are positive.
        assert!([r[0], r[1], r[2], r[3], r[6]].iter().all(|v| *v > 0.0), "{label}: {r:?}\n{out}");
    }
    assert_eq!((grid[1], grid[3]), (1.0, 1.0), "the full grid is the baseline");
    assert_eq!(grid[6], 2.0 * 256.0 * 256.0, "a 257² grid draws 2 · 256² triangles");
    assert!(out.contains("LOD's split: LodTree::new"), "{out}");
    // A bad size is refused as a usage error.
    let o = common::ashlar(dir.path(), &["bench", "terrain", "--size", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
}
