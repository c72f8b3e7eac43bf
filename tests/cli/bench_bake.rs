//! `ashlar bench bake` on a 200k-triangle torus and a 256² map: every row is printed with
//! positive, finite figures, the baselines are their own unit, each ratio is the quotient of
//! the figures printed beside it, the scratch OBJ files are gone afterwards, and bad options
//! are refused. Nothing here compares speeds.

use crate::common;

const LOAD: &str = "baseline: load, obj::load + Mesh::from_obj_file_vertices (simplify)";
const LOAD_MESH: &str = "load, load_mesh (bake-normals and the renderer)";
const SIMPLIFY: &str = "simplify, meshoptimizer, normals recomputed";
const ONE: &str = "baseline: bake, one thread";
const ALL: &str = "bake, all threads (rayon's global pool)";

/// The numbers after `label` on its row of a table, `n` of them.
fn row(out: &str, label: &str, n: usize) -> Vec<f64> {
    let line = out.lines().find(|l| l.trim_start().starts_with(label)).unwrap_or_else(|| panic!("no row `{label}` in:\n{out}"));
    let rest = &line.trim_start()[label.len()..];
    let nums: Vec<f64> = rest.split_whitespace().filter_map(|w| w.trim_end_matches('x').parse().ok()).collect();
    assert_eq!(nums.len(), n, "row `{line}`");
    assert!(nums.iter().all(|v| v.is_finite() && *v > 0.0), "row `{line}`: every figure positive and finite");
    nums
}

/// The number after `prefix` in `out` (up to the next space or `x;`).
fn after(out: &str, prefix: &str) -> f64 {
    let rest = out.split(prefix).nth(1).unwrap_or_else(|| panic!("no `{prefix}` in:\n{out}"));
    let word = rest.split_whitespace().next().unwrap().trim_end_matches(';').trim_end_matches('x');
    word.parse().unwrap_or_else(|_| panic!("`{prefix}` is followed by `{word}`"))
}

/// `printed` is `a / b` up to the rounding of all three (four significant digits for the
/// figures, three decimals for the ratio).
fn quotient(printed: f64, a: f64, b: f64, what: &str) {
    let q = a / b;
    assert!((printed - q).abs() <= 6e-4 + 2e-3 * q, "{what}: printed {printed}, figures give {a} / {b} = {q}");
}

#[test]
fn bench_bake_prints_every_figure_and_its_ratios() {
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let o = common::ashlar(
        dir.path(),
        &["bench", "bake", "--triangles", "200000", "--size", "256", "--repeats", "2", "--work-dir", work.to_str().unwrap()],
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.starts_with("ashlar bench bake: dense torus of "), "{out}");
    let threads = after(&out, "a texel; ");
    assert!(threads >= 1.0 && out.contains("CPU threads (available_parallelism)"), "{out}");
    let pool = after(&out, "rayon's global pool ");

    // Mesh steps: time (ms), ratio to the simplify load.
    let (load, load_mesh, simplify) = (row(&out, LOAD, 2), row(&out, LOAD_MESH, 2), row(&out, SIMPLIFY, 2));
    assert_eq!(load[1], 1.0, "the load is the mesh steps' unit");
    quotient(load_mesh[1], load_mesh[0], load[0], "load_mesh over load");
    quotient(simplify[1], simplify[0], load[0], "simplify over load");
    assert!(out.contains("triangles to 500 (budget 500)"), "{out}");

    // Bakes: threads, BVH (ms), its ratio, cast (ms), M rays/s, its ratio.
    let (one, all) = (row(&out, ONE, 6), row(&out, ALL, 6));
    assert_eq!(one[0], 1.0, "{out}");
    assert_eq!(all[0], pool, "{out}");
    assert_eq!((one[2], one[5]), (1.0, 1.0), "one thread is the bakes' unit");
    quotient(all[2], all[1], one[1], "BVH time, all threads over one");
    quotient(all[5], all[4], one[4], "rays/s, all threads over one");
    // Rays a second are the rays over the cast time.
    let rays = after(&out, "each bake: ");
    assert_eq!(rays, 256.0 * 256.0, "one sample per covered texel, and the torus covers the square: {out}");
    for r in [&one, &all] {
        quotient(r[4], rays / 1e6, r[3] / 1e3, "M rays/s as rays over cast");
    }

    // Where /proc says, how many cores the bakes kept busy.
    if out.contains("cores busy") {
        let busy = after(&out, "during the bakes: ");
        assert!(busy > 0.0 && busy.is_finite(), "{out}");
    }

    // The summary restates the ratios, each relative to what it says.
    let n = if pool == 1.0 { "1 thread".to_string() } else { format!("{pool} threads") };
    let rate = after(&out, &format!("rays/s on {n} over rays/s on 1 thread = "));
    quotient(rate, all[4], one[4], "summary rays/s ratio");
    let bvh = after(&out, &format!("BVH build time on 1 thread over on {n} = "));
    quotient(bvh, one[1], all[1], "summary BVH ratio");
    let simp = after(&out, "simplify time over load time (simplify's load) = ");
    quotient(simp, simplify[0], load[0], "summary simplify ratio");
    let lm = after(&out, "load_mesh time over simplify's load time = ");
    quotient(lm, load_mesh[0], load[0], "summary load_mesh ratio");

    // The scratch OBJ files are removed.
    let left: Vec<_> = std::fs::read_dir(&work).unwrap().collect();
    assert!(left.is_empty(), "the bench left {left:?} behind");

    // Bad options are refused as usage errors, naming the option, before any work.
    for (args, name) in [
        (&["--size", "0"][..], "--size"),
        (&["--triangles", "1000", "--low", "1000"][..], "--low"),
        (&["--samples", "0"][..], "--samples"),
        (&["--work-dir", "no/such/folder"][..], "--work-dir"),
    ] {
        let mut all = vec!["bench", "bake"];
        all.extend_from_slice(args);
        let o = common::ashlar(dir.path(), &all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(name), "{args:?}: {err}");
    }
}
