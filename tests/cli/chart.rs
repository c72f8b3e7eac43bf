//! `ashlar chart --quick`: the files are valid, hold the expected series, and the orderings
//! the theory promises hold on the reference error.

use crate::common;

use std::path::Path;

use serde_json::Value;

fn family(dir: &Path, name: &str) -> Value {
    let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn points<'a>(f: &'a Value, method: &str) -> Vec<&'a Value> {
    f["points"].as_array().unwrap().iter().filter(|p| p["method"] == method).collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn quick_charts_are_valid_and_the_promised_orderings_hold() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    // `cubemaps` has a test of its own below.
    let o = common::ashlar(dir.path(), &["chart", "filters", "mips", "msaa", "compilers", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("ashlar chart --quick took {:.1} s", started.elapsed().as_secs_f64());
    let out = dir.path().join("charts");
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    for name in ["filters", "mips", "msaa", "compilers"] {
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("Pareto front"), "{name}.svg");
        let png = image::open(out.join(format!("{name}.png"))).unwrap();
        assert!(png.width() >= 960 && png.height() >= 560, "{name}.png is {}x{}", png.width(), png.height());
        assert!(index.contains(&format!("<section id=\"{name}\"")) && index.contains(&format!("href=\"{name}.svg\"")), "index shows {name}");
        assert!(svg.contains("class=\"point-label\"") && svg.matches("<title>").count() >= family(&out, name)["points"].as_array().unwrap().len(), "{name}.svg: labels and a tooltip a point");
        let f = family(&out, name);
        assert_eq!(f["quick"], true);
        assert!(!f["note"].as_str().unwrap().is_empty() && !f["reference"].as_str().unwrap().is_empty());
        for p in f["points"].as_array().unwrap() {
            assert!(num(&p["time_ms"]) > 0.0 && num(&p["ratio"]) > 0.0, "{p}");
            assert!(num(&p["flip"]).is_finite() && num(&p["rmse"]).is_finite(), "{p}");
        }
    }

    let filters = family(&out, "filters");
    // Every (filter, anisotropy) was measured: as a point, or collapsed into the point whose
    // image it repeats (its label in `same_image_as`); each point has its timing sweeps.
    let names = |p: &Value| -> Vec<f64> {
        let own = num(&p["params"]["anisotropy"]);
        let same = p["params"]["same_image_as"].as_array().cloned().unwrap_or_default();
        std::iter::once(own).chain(same.iter().map(|n| n.as_str().unwrap().rsplit_once(" x").unwrap().1.parse().unwrap())).collect()
    };
    for min in ["NEAREST", "LINEAR", "NEAREST_MIPMAP_NEAREST", "LINEAR_MIPMAP_NEAREST", "NEAREST_MIPMAP_LINEAR", "LINEAR_MIPMAP_LINEAR"] {
        let mut aniso: Vec<f64> = points(&filters, min).iter().flat_map(|p| names(p)).collect();
        aniso.sort_by(f64::total_cmp);
        assert_eq!(aniso, [1.0, 2.0, 4.0, 8.0, 16.0], "{min}");
        for p in points(&filters, min) {
            assert!(p["spread"]["ms"].as_array().unwrap().len() >= 2, "two sweeps in a quick run: {p}");
        }
    }
    let at = |min: &str, a: f64| *points(&filters, min).iter().find(|p| names(p).contains(&a)).unwrap();
    let (trilinear, nearest) = (at("LINEAR_MIPMAP_LINEAR", 1.0), at("NEAREST", 1.0));
    assert!(
        num(&trilinear["extra"]["far_flip"]) < num(&nearest["extra"]["far_flip"]),
        "trilinear must beat NEAREST on the far field: {} vs {}",
        trilinear["extra"]["far_flip"],
        nearest["extra"]["far_flip"]
    );
    assert!(num(&at("LINEAR_MIPMAP_LINEAR", 16.0)["flip"]) <= num(&trilinear["flip"]), "anisotropy 16 not worse than 1 under trilinear");
    // Anisotropy is dropped for point and level-0 filters: their image does not change, so
    // they are one point.
    assert_eq!(points(&filters, "NEAREST").len(), 1, "NEAREST x1 to x16 made one image");
    assert!(!filters["conclusions"].as_array().unwrap().is_empty(), "a computed conclusion");
    // Far-off UV offsets render the board at offset 0 (the offset is wrapped on the CPU).
    for o in filters["measurements"]["uv_offsets"].as_array().unwrap() {
        assert!(num(&o["flip_vs_offset_0"]) < 1e-3, "{o}");
    }

    let msaa = family(&out, "msaa");
    for scene in ["cube", "bunny"] {
        let edge = |n: &str| num(&points(&msaa, n).iter().find(|p| p["params"]["scene"] == scene).unwrap()["extra"]["edge_rmse"]);
        assert!(edge("4x") < edge("1x"), "{scene}: 4x edge error {} not below 1x {}", edge("4x"), edge("1x"));
    }

    let mips = family(&out, "mips");
    let mut even = 0;
    for p in points(&mips, "blit") {
        if p["extra"]["even_size"] == true {
            even += 1;
            assert!(num(&p["extra"]["level1_max_diff_vs_cpu_box_255"]) <= 1.0, "blit and CPU box differ at level 1: {p}");
        }
    }
    assert!(even >= 2, "the even sizes were measured");
    for m in ["cpu-box", "cpu-lanczos3"] {
        assert_eq!(points(&mips, m).len(), 4, "{m}: two images at two sizes");
    }

    let compilers = family(&out, "compilers");
    assert_eq!(points(&compilers, "glslang").len(), points(&compilers, "naga").len());
    assert!(points(&compilers, "naga").len() >= 4, "the built-in cube and every example scene");
}

#[test]
fn quick_cubemaps_chart_is_valid_and_its_orderings_hold() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let o = common::ashlar(dir.path(), &["chart", "cubemaps", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("ashlar chart cubemaps --quick took {:.1} s", started.elapsed().as_secs_f64());
    let out = dir.path().join("charts");
    let svg = std::fs::read_to_string(out.join("cubemaps.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("Pareto front"));
    let png = image::open(out.join("cubemaps.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1600, 1160), "four panels: mirror, inside, and the two glossy skies");
    assert!(std::fs::read_to_string(out.join("index.html")).unwrap().contains("<section id=\"cubemaps\""));
    let f = family(&out, "cubemaps");
    assert_eq!(f["quick"], true);
    for p in f["points"].as_array().unwrap() {
        assert!(num(&p["time_ms"]) > 0.0 && num(&p["ratio"]) > 0.0, "{p}");
        assert!(num(&p["flip"]).is_finite() && num(&p["flip"]) > 0.0 && num(&p["rmse"]).is_finite(), "{p}");
    }
    let at = |method: &str, key: &str, value: &str| {
        let p = points(&f, method).into_iter().find(|p| p["params"][key].to_string().trim_matches('"') == value);
        p.unwrap_or_else(|| panic!("no {method} point with {key} = {value}")).clone()
    };
    // Each series ran the path it names.
    for p in points(&f, "GPU conversion") {
        assert_eq!(p["extra"]["made"], "GpuConverted", "{p}");
    }
    for p in points(&f, "CPU conversion") {
        assert_eq!(p["extra"]["made"], "CpuConverted", "{p}");
    }
    // Larger faces are no worse, and 64² is measurably worse than 256² on a 256² sphere.
    let gpu = |face: &str| num(&at("GPU conversion", "face", face)["flip"]);
    assert!(gpu("256") < 0.97 * gpu("64"), "face 256 {} not below face 64 {}", gpu("256"), gpu("64"));
    // The GPU conversion and the CPU reference conversion give the same error within 10%.
    for face in ["64", "128"] {
        let (g, c) = (gpu(face), num(&at("CPU conversion", "face", face)["flip"]));
        assert!((g - c).abs() <= 0.1 * g, "face {face}: GPU {g} vs CPU {c}");
    }
    // A coarser sphere mesh bends the normals further from the analytic sphere's.
    let mesh = |m: &str| num(&at("tessellation", "mesh", m)["flip"]);
    assert!(mesh("12x6") > mesh("48x24") && mesh("48x24") > mesh("96x48"), "tessellation errors out of order");
    // The atlas matches the cube map inside its faces and is worse at their borders.
    let (cube, atlas) = (&points(&f, "cube map, inside")[0]["extra"], &points(&f, "2D atlas, inside")[0]["extra"]);
    let (ci, ai) = (num(&cube["interior_flip"]), num(&atlas["interior_flip"]));
    assert!((ci - ai).abs() <= 0.1 * ci, "interiors differ: cube map {ci}, atlas {ai}");
    assert!(num(&atlas["border_flip"]) > 1.5 * num(&cube["border_flip"]), "atlas borders {} vs cube map {}", atlas["border_flip"], cube["border_flip"]);
    glossy_holds_to_its_lobe(&f);
}

/// Issue 22, section 5: with the default prefilter every Ns is within 3 % of the brute-force
/// GGX convolution on both skies; few samples are measurably worse; the reference converged.
fn glossy_holds_to_its_lobe(f: &Value) {
    for check in f["measurements"]["glossy_references"].as_array().unwrap() {
        assert!(num(&check["blocked_vs_every_texel_max"]) < 0.005, "the blocked reference sum is off: {check}");
    }
    let all: Vec<&Value> = f["points"].as_array().unwrap().iter().filter(|p| p["method"].as_str().unwrap().starts_with("glossy")).collect();
    for sky in ["courtyard.exr", "generated sun"] {
        for ns in [1.0, 20.0, 1000.0] {
            let of = |sweep: &str| -> Vec<&Value> {
                all.iter().copied().filter(|p| p["params"]["panel"].as_str().unwrap().ends_with(sky) && num(&p["params"]["ns"]) == ns && p["params"]["sweep"] == sweep).collect()
            };
            let default = of("default");
            assert_eq!(default.len(), 1, "{sky} Ns {ns}: one default point");
            let err = num(&default[0]["flip"]);
            assert!(err <= 0.03, "{sky} Ns {ns}: the default prefilter is {:.2} % from the GGX reference", err * 100.0);
            assert!(err >= num(&default[0]["extra"]["error_of_the_reference_in_8_bits"]), "{sky} Ns {ns}: below the 8-bit floor");
            let few = of("samples").into_iter().find(|p| num(&p["params"]["samples"]) == 64.0).expect("a 64-sample point");
            assert!(num(&few["flip"]) > 1.3 * err, "{sky} Ns {ns}: 64 samples {} not worse than the default {err}", few["flip"]);
        }
    }
}

#[test]
fn quick_tangents_chart_measures_the_seeds_claim() {
    let dir = tempfile::tempdir().unwrap();
    // A family an earlier run left: the index keeps it (read back from its JSON).
    std::fs::create_dir_all(dir.path().join("charts")).unwrap();
    let earlier = r#"{"name": "mips", "title": "earlier <mips>", "note": "n", "reference": "r", "baseline": "b", "device": "d", "points": []}"#;
    std::fs::write(dir.path().join("charts/mips.json"), earlier).unwrap();
    let started = std::time::Instant::now();
    let o = common::ashlar(dir.path(), &["chart", "tangents", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("ashlar chart tangents --quick took {:.1} s", started.elapsed().as_secs_f64());
    let out = dir.path().join("charts");
    let svg = std::fs::read_to_string(out.join("tangents.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("mikktspace, torus"));
    assert!(image::open(out.join("tangents.png")).unwrap().width() > 0);
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(index.contains("<section id=\"tangents\""));
    let (mips, tangents) = (index.find("<section id=\"mips\"").expect("the earlier family stays"), index.find("<section id=\"tangents\"").unwrap());
    assert!(mips < tangents && index.contains("earlier &lt;mips&gt;"), "in FAMILIES order, escaped");
    let f = family(&out, "tangents");
    assert_eq!(f["quick"], true);
    for p in f["points"].as_array().unwrap() {
        assert!(num(&p["time_ms"]) > 0.0 && num(&p["ratio"]) > 0.0, "{p}");
        assert!(num(&p["flip"]).is_finite() && num(&p["extra"]["angle_mean_deg"]).is_finite(), "{p}");
        assert!(num(&p["extra"]["flip_pixels"]) > 1000.0, "FLIP measured over the object: {p}");
    }
    for shape in ["sphere", "torus"] {
        let series = |method: &str| -> Vec<Value> {
            let s: Vec<Value> = points(&f, method).into_iter().filter(|p| p["params"]["shape"] == shape).cloned().collect();
            assert_eq!(s.len(), 3, "{method} {shape}: three resolutions");
            s
        };
        let angle = |p: &Value| num(&p["extra"]["angle_mean_deg"]);
        let (seed, gs, mikk) = (series("seed"), series("seed_gram_schmidt"), series("mikktspace"));
        // The seed's claim: the error falls as the triangles shrink, at every step.
        for w in seed.windows(2) {
            assert!(angle(&w[1]) < angle(&w[0]), "{shape}: seed error does not fall: {} then {}", angle(&w[0]), angle(&w[1]));
        }
        // The map was baked in MikkTSpace: read in it, the coarsest mesh is already far better,
        // in angle and in the render.
        assert!(angle(&mikk[0]) < 0.5 * angle(&seed[0]), "{shape}: MikkTSpace {} vs seed {} at the coarsest", angle(&mikk[0]), angle(&seed[0]));
        assert!(num(&mikk[0]["flip"]) < num(&seed[0]["flip"]), "{shape}: FLIP MikkTSpace {} vs seed {}", mikk[0]["flip"], seed[0]["flip"]);
        assert!(gs.iter().all(|p| angle(p).is_finite()));
    }
}

#[test]
fn quick_bump_chart_orders_the_methods() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let o = common::ashlar(dir.path(), &["chart", "bump", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("ashlar chart bump --quick took {:.1} s", started.elapsed().as_secs_f64());
    let out = dir.path().join("charts");
    let svg = std::fs::read_to_string(out.join("bump.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("Pareto front") && svg.contains("CPU ray-cast"));
    let png = image::open(out.join("bump.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1600, 600), "two panels");
    assert!(std::fs::read_to_string(out.join("index.html")).unwrap().contains("<section id=\"bump\""));
    let f = family(&out, "bump");
    assert_eq!(f["quick"], true);
    assert_eq!(f["points"].as_array().unwrap().len(), 14);
    for p in f["points"].as_array().unwrap() {
        assert!(num(&p["time_ms"]) > 0.0 && num(&p["ratio"]) > 0.0, "{p}");
        assert!(num(&p["flip"]).is_finite() && num(&p["extra"]["flip_raycast"]).is_finite(), "{p}");
    }
    let one = |method: &str| points(&f, method)[0].clone();
    let (flat, bump, normals) = (one("no map"), one("derivative bump"), one("height to normal map"));
    let pom64 = points(&f, "parallax occlusion").into_iter().find(|p| p["params"]["layers"] == 64).unwrap().clone();
    let levels: Vec<Value> = points(&f, "displacement").into_iter().cloned().collect();
    assert_eq!(levels.iter().map(|p| num(&p["params"]["levels"])).collect::<Vec<_>>(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    for key in ["flip", "flip_raycast"] {
        let e = |p: &Value| if key == "flip" { num(&p["flip"]) } else { num(&p["extra"][key]) };
        // Every way of showing the field is closer than not showing it.
        for p in f["points"].as_array().unwrap().iter().filter(|p| p["method"] != "no map") {
            assert!(e(p) < e(&flat), "{key}: {} ({}) not below no map ({})", p["params"]["label"], e(p), e(&flat));
        }
        // Finer displacement is closer. Levels 1-3 draw alike (their vertices read the mip level
        // as coarse as their spacing, one height a cell: the quad is lifted whole); from 3 on
        // each level falls by a quarter or more (measured 0.75, 0.56, 0.66 of the one before).
        for w in levels.windows(2) {
            assert!(e(&w[1]) <= e(&w[0]) + 1e-3, "{key}: displacement error rises: {} then {}", e(&w[0]), e(&w[1]));
        }
        for w in levels[2..].windows(2) {
            assert!(e(&w[1]) < 0.9 * e(&w[0]), "{key}: {} then {}", e(&w[0]), e(&w[1]));
        }
        // Moving the geometry beats shading alone.
        assert!(e(&levels[5]) < 0.6 * e(&bump).min(e(&normals)), "{key}: subdivide 6 {} vs bump {} / normal map {}", e(&levels[5]), e(&bump), e(&normals));
    }
    // Parallax occlusion sees the bumps' sides: closer in linear light than derivative bumps
    // (measured 0.053 against 0.055, and 0.055 against 0.060 against the ray-cast), though its
    // FLIP is not (no silhouettes, and the floor's UVs march past the quad's edges).
    for key in ["mean_abs_linear", "mean_abs_linear_raycast"] {
        assert!(num(&pom64["extra"][key]) < num(&bump["extra"][key]), "{key}: POM 64 {} vs bump {}", pom64["extra"][key], bump["extra"][key]);
    }
    // The two references agree better with each other than any fixed method does with the
    // ray-cast (adaptive tessellation may cut finer than the reference, so it is left out).
    let agree = num(&f["measurements"]["reference_vs_raycast"]["flip"]);
    for p in f["points"].as_array().unwrap().iter().filter(|p| p["method"] != "displacement, adaptive") {
        assert!(agree < num(&p["extra"]["flip_raycast"]), "reference vs ray-cast {agree}, {}: {}", p["params"]["label"], p["extra"]["flip_raycast"]);
    }
    // The adaptive point says what the renderer drew.
    let adaptive = one("displacement, adaptive");
    let (label, pipelines) = (adaptive["params"]["label"].as_str().unwrap(), adaptive["extra"]["pipelines"].as_str().unwrap());
    match label {
        "adaptive (tessellated)" => assert!(pipelines.contains("+displacement (tessellated"), "{pipelines}"),
        l => assert!(l.starts_with("adaptive (fell back to ") && pipelines.contains("+displacement (subdivided)"), "{l}: {pipelines}"),
    }
}

#[test]
fn quick_noise_chart_keeps_far_coordinates_where_naive_f32_loses_them() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let o = common::ashlar(dir.path(), &["chart", "noise", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("ashlar chart noise --quick took {:.1} s", started.elapsed().as_secs_f64());
    let out = dir.path().join("charts");
    let svg = std::fs::read_to_string(out.join("noise.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("naive f32, 2D") && svg.contains("GPU 3D"));
    let png = image::open(out.join("noise.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1280, 640), "two panels");
    assert!(std::fs::read_to_string(out.join("index.html")).unwrap().contains("<section id=\"noise\""));
    let f = family(&out, "noise");
    assert_eq!(f["quick"], true);
    assert!(!f["note"].as_str().unwrap().is_empty() && !f["reference"].as_str().unwrap().is_empty());
    // Every path, dimension, octave count (quick: 1, 4, 16) and interpolation.
    for method in ["CPU 2D", "GPU 2D", "CPU 3D", "GPU 3D"] {
        let series = points(&f, method);
        assert_eq!(series.len(), 3 * 4, "{method}");
        for p in series {
            assert!(num(&p["time_ms"]) > 0.0 && num(&p["ratio"]) > 0.0 && num(&p["extra"]["ns_per_sample"]) > 0.0, "{p}");
            let e = num(&p["flip"]);
            // The CPU computes in f64: its error is the f32 rounding of a value below 1 (2^-25
            // at most); the GPU is held to the issue's 1e-6.
            let bound = if method.starts_with("CPU") { 3.0e-8 } else { 1e-6 };
            assert!(e.is_finite() && e <= bound, "{method} {}: error {e} above {bound}", p["params"]);
        }
    }
    let base = points(&f, "CPU 2D").into_iter().find(|p| p["params"]["octaves"] == 1 && p["params"]["interp"] == "linear").unwrap().clone();
    assert!((num(&base["ratio"]) - 1.0).abs() < 1e-9, "the baseline is CPU 2D, 1 octave, linear");
    let lc = &f["measurements"]["large_coordinates"];
    let magnitudes: Vec<f64> = lc["magnitudes"].as_array().unwrap().iter().map(num).collect();
    assert_eq!(magnitudes.len(), 10);
    assert_eq!((magnitudes[0], magnitudes[7], magnitudes[9]), (1.0, 1e7, 1e9));
    let series = |method: &str, dims: u64| -> Vec<f64> {
        let s = lc["series"].as_array().unwrap().iter().find(|s| s["method"] == method && s["dims"] == dims);
        s.unwrap_or_else(|| panic!("no {method} {dims}D series"))["max_error"].as_array().unwrap().iter().map(num).collect()
    };
    for dims in [2, 3] {
        let naive = series("naive f32", dims);
        // f32 keeps no fraction at 1e7 (its spacing there is 1): the naive noise is far off.
        assert!(naive[7] > 1e-2 && naive[9] > 1e-2, "{dims}D: naive f32 at 1e7 {} and 1e9 {}", naive[7], naive[9]);
        // Near the origin it is the same definition, so it agrees.
        assert!(naive[0] < 1e-5, "{dims}D: naive f32 at 1 is {}", naive[0]);
        for method in ["GPU", "CPU"] {
            for (m, e) in magnitudes.iter().zip(series(method, dims)) {
                assert!(e < 1e-5, "{method} {dims}D at {m}: {e}");
            }
        }
    }
}

#[test]
fn quick_solid_chart_weighs_stored_against_procedural() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::ashlar(dir.path(), &["chart", "solid", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = family(&dir.path().join("charts"), "solid");
    assert_eq!(f["quick"], true);
    let procedural = points(&f, "procedural");
    let stored = points(&f, "stored 3D");
    assert_eq!((procedural.len(), stored.len()), (1, 2), "quick: procedural, 32³ and 64³");
    assert_eq!(num(&procedural[0]["ratio"]), 1.0);
    assert_eq!(num(&procedural[0]["extra"]["bytes"]), 0.0, "procedural stores nothing");
    let (s32, s64) = (stored[0], stored[1]);
    assert_eq!((num(&s32["params"]["resolution"]), num(&s64["params"]["resolution"])), (32.0, 64.0));
    // The cylinder's bounds are a cube, so 32 voxels a side: 32³ + 16³ + ... + 1 bytes.
    assert_eq!(num(&s32["extra"]["bytes"]), 37449.0);
    assert!(num(&s64["extra"]["bytes"]) > 7.0 * num(&s32["extra"]["bytes"]));
    assert!(s32["params"]["label"].as_str().unwrap().contains("KiB"), "labelled with its memory");
    // More voxels hold more of the wood: the error against the 4x procedural render falls.
    assert!(num(&s64["flip"]) < num(&s32["flip"]), "64³ {} against 32³ {}", s64["flip"], s32["flip"]);
    for p in procedural.iter().chain(&stored) {
        assert!(num(&p["flip"]).is_finite() && num(&p["time_ms"]) > 0.0, "{p}");
    }
}

#[test]
fn quick_terrain_chart_weighs_level_of_detail_against_full_grids() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let o = common::ashlar(dir.path(), &["chart", "terrain", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("ashlar chart terrain --quick took {:.1} s", started.elapsed().as_secs_f64());
    let out = dir.path().join("charts");
    let svg = std::fs::read_to_string(out.join("terrain.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("triangles drawn"), "terrain.svg");
    assert!(image::open(out.join("terrain.png")).is_ok());
    let f = family(&out, "terrain");
    assert_eq!(f["quick"], true);
    assert!(f["note"].as_str().unwrap().contains("tessellation"), "the note describes the tessellation series");
    let tris = |p: &Value| num(&p["extra"]["triangles"]);
    for terrain in ["noise", "dem"] {
        let full = points(&f, &format!("full grid ({terrain})"));
        let lod = points(&f, &format!("auto LOD ({terrain})"));
        let res: Vec<f64> = full.iter().map(|p| num(&p["params"]["resolution"])).collect();
        assert_eq!(res, [33.0, 65.0, 129.0], "{terrain}: quick grids");
        let errs: Vec<f64> = lod.iter().map(|p| num(&p["params"]["pixel_error"])).collect();
        assert_eq!(errs, [1.0, 4.0], "{terrain}: quick LOD points");
        for p in full.iter().chain(&lod) {
            assert!(num(&p["time_ms"]) > 0.0 && num(&p["ratio"]) > 0.0 && num(&p["flip"]).is_finite(), "{p}");
            assert!(tris(p) > 0.0 && !p["params"]["label"].as_str().unwrap().is_empty(), "labelled with its triangles: {p}");
        }
        // The ratios are to the 65² grid of the same terrain; an N² grid draws 2(N − 1)².
        assert_eq!(num(&full[1]["ratio"]), 1.0, "{terrain}");
        for p in &full {
            let n = num(&p["params"]["resolution"]);
            assert_eq!(tris(p), 2.0 * (n - 1.0) * (n - 1.0), "{p}");
        }
        assert!(full.windows(2).all(|w| tris(w[0]) < tris(w[1])), "{terrain}: triangles grow with resolution");
        // A looser error bound refines less.
        let (at1, at4) = (lod[0], lod[1]);
        assert!(tris(at4) < tris(at1), "{terrain}: LOD at 4 px draws {} triangles, at 1 px {}", tris(at4), tris(at1));
        assert!(num(&at1["extra"]["max_error_px"]) <= 1.0 && num(&at4["extra"]["max_error_px"]) <= 4.0, "{terrain}: {at1} {at4}");
        // Under a pixel of geometric error, LOD is no worse than the coarsest grid, whose 4
        // texels a vertex miss many pixels' worth of relief; nor much worse than the full grid.
        assert!(num(&at1["flip"]) <= num(&full[0]["flip"]), "{terrain}: LOD at 1 px FLIP {} against the 33² grid's {}", at1["flip"], full[0]["flip"]);
        assert!(num(&at1["flip"]) <= num(&full[2]["flip"]) + 0.01, "{terrain}: LOD at 1 px {} against the full grid's {}", at1["flip"], full[2]["flip"]);
        // Tessellation (lavapipe has tessellationShader): 65² patches raised and cut on the GPU
        // land closer to the field than the 65² grid they start from.
        let tess = points(&f, &format!("tessellation ({terrain})"));
        assert_eq!(tess.len(), 1, "{terrain}: one tessellation point");
        assert!(num(&tess[0]["flip"]) < num(&full[1]["flip"]), "{terrain}: tessellated {} against the 65² grid's {}", tess[0]["flip"], full[1]["flip"]);
    }
}

#[test]
fn quick_bake_chart_shows_what_a_normal_map_recovers_and_what_a_mismatched_frame_costs() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::ashlar(dir.path(), &["chart", "bake", "--quick", "--out-dir", "charts"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("charts");
    let svg = std::fs::read_to_string(out.join("bake.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("grazing view"), "bake.svg has the grazing panel");
    assert!(image::open(out.join("bake.png")).is_ok());
    let f = family(&out, "bake");
    assert_eq!(f["quick"], true);
    let plain = points(&f, "simplified");
    let mapped = points(&f, "simplified + normal map");
    let tris = |p: &Value| num(&p["params"]["triangles"]);
    assert_eq!(plain.iter().map(|p| tris(p)).collect::<Vec<_>>(), [100.0, 500.0, 5000.0], "quick budgets, met exactly");
    assert_eq!(mapped.len(), 3);
    for (p, m) in plain.iter().zip(&mapped) {
        assert_eq!(p["extra"]["flip_views"].as_array().unwrap().len(), 3, "three views");
        assert!(num(&m["time_ms"]) > 0.0 && num(&m["ratio"]) > 0.0, "{m}");
        // The map recovers shading the simplified mesh lost, in every view but at the
        // silhouette; from 500 triangles up, by a clear margin.
        if tris(p) >= 500.0 {
            assert!(num(&m["flip"]) < 0.8 * num(&p["flip"]), "{} triangles: mapped {} vs plain {}", tris(p), m["flip"], p["flip"]);
        }
        // 100 triangles stray further from the torus than the default search (5% of the
        // bounds) in a few places; from 500 up every texel finds it.
        let missed = num(&m["extra"]["detail"]["no_hit"]);
        assert!(if tris(p) >= 500.0 { missed == 0.0 } else { missed < 0.01 * 256.0 * 256.0 }, "{m}");
    }
    // More triangles, less error, with or without the map.
    assert!(num(&plain[2]["flip"]) < num(&plain[1]["flip"]) && num(&plain[1]["flip"]) < num(&plain[0]["flip"]));
    // On the grid atlas, reading a map in the other frame than it was baked in is worse than
    // either matched pair.
    let one = |m: &str| num(&points(&f, m)[0]["flip"]);
    let matched = one("grid atlas: MikkTSpace bake and render").max(one("grid atlas: seed bake and render"));
    for m in ["mismatch: grid atlas, seed bake, MikkTSpace render", "mismatch: grid atlas, MikkTSpace bake, seed render"] {
        assert!(one(m) > 1.1 * matched, "{m}: {} vs matched {matched}", one(m));
    }
}
