//! Where normal baking fails, and what it does there: a LOW triangle degenerate in UV, a
//! HIGH with a hole (rays miss; counted, flat), LOW wholly inside and wholly outside HIGH (the
//! two-way search finds it), a `--max-distance` too small to reach anything (refused, not a
//! silent flat map), and mirrored UV islands (MikkTSpace's sign; the render matches the dense
//! mesh on both halves).

use crate::common;

use std::path::Path;

use ashlar::model::{primitives, Mesh};
use common::bake::{bake, bumpy_sphere, flip, no_hit, render, scene, write_obj};

fn texels(path: &Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

fn scaled(mut m: Mesh, s: f32) -> Mesh {
    for p in &mut m.positions {
        *p = p.map(|c| c * s);
    }
    m
}

/// Replaces `m`'s streams with these triangles, keeping its one material.
fn with_triangles(mut m: Mesh, positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, uvs: Vec<[f32; 2]>, indices: Vec<u32>) -> Mesh {
    let count = indices.len() as u32;
    m.positions = positions;
    m.normals = normals;
    m.texcoords = Some(uvs);
    m.indices = indices;
    m.ranges.truncate(1);
    m.ranges[0].count = count;
    m.groups.truncate(1);
    m.groups[0].count = count / 3;
    m
}

#[test]
fn a_triangle_degenerate_in_uv_covers_nothing_and_breaks_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = primitives::sphere(24, 12);
    let (mut p, mut n, mut t, mut i) = (m.positions.clone(), m.normals.clone(), m.texcoords.clone().unwrap(), m.indices.clone());
    // Triangle 300 (mid-latitude) gets corners of its own, all at its first corner's UV.
    let k = 300 * 3;
    let uv = t[i[k] as usize];
    for j in 0..3 {
        let v = i[k + j] as usize;
        p.push(p[v]);
        n.push(n[v]);
        t.push(uv);
        i[k + j] = p.len() as u32 - 1;
    }
    write_obj(&d.join("low.obj"), &with_triangles(m.clone(), p, n, t, i));
    write_obj(&d.join("high.obj"), &bumpy_sphere(256, 128, 0.04));
    for tangents in ["mikktspace", "seed"] {
        let (ok, out, err) = bake(d, &["high.obj", "low.obj", "-o", "n.png", "--size", "512", "--tangents", tangents]);
        assert!(ok, "{err}");
        assert!(err.contains("degenerate in UV: 1 triangles"), "{err}");
        assert_eq!(no_hit(&out), 0);
        let eye = [0.0, 0.6, 3.4];
        let dense = render(d, "dense", &scene("high.obj", None, 192, eye));
        let plain = render(d, "plain", &scene("low.obj", None, 192, eye));
        let mapped = render(d, "mapped", &scene("low.obj", Some(("n.png", tangents)), 192, eye));
        let (without, with) = (flip(&dense, &plain), flip(&dense, &mapped));
        assert!(with < 0.6 * without, "{tangents}: {with:.4} vs {without:.4}");
    }
}

#[test]
fn rays_through_a_hole_in_high_miss_are_counted_and_stay_flat() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let high = bumpy_sphere(256, 128, 0.04);
    let uv = high.texcoords.clone().unwrap();
    // Cut out every triangle whose centroid has u in [0.2, 0.3]: a band from pole to pole.
    let kept: Vec<u32> = high
        .indices
        .chunks_exact(3)
        .filter(|c| {
            let u = c.iter().map(|&i| uv[i as usize][0]).sum::<f32>() / 3.0;
            !(0.2..0.3).contains(&u)
        })
        .flatten()
        .copied()
        .collect();
    let holed = with_triangles(high.clone(), high.positions.clone(), high.normals.clone(), uv, kept);
    write_obj(&d.join("holed.obj"), &holed);
    write_obj(&d.join("low.obj"), &primitives::sphere(48, 24));
    let (ok, out, err) = bake(d, &["holed.obj", "low.obj", "-o", "n.png", "--size", "512"]);
    assert!(ok, "{err}");
    let missed = no_hit(&out);
    let share = missed as f64 / (512.0 * 512.0);
    assert!((0.07..0.105).contains(&share), "a tenth of the u range is open: {missed} texels, {share:.3}");
    let img = texels(&d.join("n.png"));
    let flat = |p: &image::Rgb<u8>| (127..=128).contains(&p[0]) && (127..=128).contains(&p[1]) && p[2] >= 254;
    // Inside the band (u 0.22..0.28) every texel is LOW's own normal: flat.
    for y in 0..512 {
        for x in (0.22 * 512.0) as u32..(0.28 * 512.0) as u32 {
            assert!(flat(img.get_pixel(x, y)), "({x}, {y}): {:?}", img.get_pixel(x, y));
        }
    }
    // Outside it the bumps are there: most texels are not flat.
    let bumpy = (0..512).filter(|&y| !flat(img.get_pixel(300, y))).count();
    assert!(bumpy > 300, "{bumpy}");
}

#[test]
fn low_inside_or_outside_high_finds_it_either_way_and_too_short_a_search_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_obj(&d.join("high.obj"), &bumpy_sphere(256, 128, 0.02));
    let mut maps = Vec::new();
    for (name, s) in [("on", 1.0), ("inside", 0.97), ("outside", 1.03)] {
        write_obj(&d.join(format!("{name}.obj")), &scaled(primitives::sphere(48, 24), s));
        let png = format!("{name}.png");
        let (ok, out, err) = bake(d, &["high.obj", &format!("{name}.obj"), "-o", &png, "--size", "256"]);
        assert!(ok, "{name}: {err}");
        assert_eq!(no_hit(&out), 0, "{name}");
        maps.push(texels(&d.join(png)));
    }
    // LOW's normals are about radial, so from inside, on and outside the rays meet HIGH at
    // about the same points: the maps agree.
    for (k, name) in [(1, "inside"), (2, "outside")] {
        let diffs: Vec<i32> = maps[0].as_raw().iter().zip(maps[k].as_raw()).map(|(&a, &b)| (a as i32 - b as i32).abs()).collect();
        let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
        // Only at the poles, where LOW's fan normals are furthest from radial, do a few differ.
        let far = diffs.iter().filter(|&&d| d > 3).count() as f64 / diffs.len() as f64;
        assert!(mean < 0.1 && far < 3e-3, "{name}: mean {mean:.3}, {far:.5} of channels off by more than 3");
    }
    // 0.97 is 0.03 inside: a search of 0.001 reaches nothing, which is refused (exit 2).
    let o = common::ashlar(d, &["bake-normals", "high.obj", "inside.obj", "-o", "none.png", "--max-distance", "0.001"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no texel hit") && err.contains("--max-distance"), "{err}");
    assert!(!d.join("none.png").exists());
}

/// A plane in XY facing +Z over x ∈ [−1, 1], y ∈ [−½, ½], as a `cols` × `rows` grid per half;
/// the right half's u is mirrored (it decreases along +x) and laid beside the left's.
fn mirrored_plane(cols: u32, rows: u32, height: impl Fn(f64, f64) -> f64) -> Mesh {
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for half in 0..2 {
        let base = p.len() as u32;
        for j in 0..=rows {
            for i in 0..=cols {
                let x = half as f64 - 1.0 + i as f64 / cols as f64;
                let y = j as f64 / rows as f64 - 0.5;
                let h = |x: f64, y: f64| height(x, y);
                let e = 1e-6;
                let (dx, dy) = ((h(x + e, y) - h(x - e, y)) / (2.0 * e), (h(x, y + e) - h(x, y - e)) / (2.0 * e));
                let l = (dx * dx + dy * dy + 1.0).sqrt();
                p.push([x as f32, y as f32, h(x, y) as f32]);
                n.push([(-dx / l) as f32, (-dy / l) as f32, (1.0 / l) as f32]);
                let u = if half == 0 { (x + 1.0) * 0.45 } else { 1.0 - x * 0.45 };
                t.push([u as f32, (y + 0.5) as f32]);
            }
        }
        for j in 0..rows {
            for i in 0..cols {
                let a = base + j * (cols + 1) + i;
                let (b, c, dd) = (a + 1, a + cols + 2, a + cols + 1);
                idx.extend_from_slice(&[a, b, c, a, c, dd]);
            }
        }
    }
    with_triangles(primitives::quad(), p, n, t, idx)
}

#[test]
fn mirrored_uv_islands_shade_like_the_dense_mesh_on_both_halves() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Odd in x, so a mirror that is not undone shows: the right half's slopes would flip.
    let h = |x: f64, y: f64| 0.04 * (3.0 * std::f64::consts::PI * x).sin() * (2.0 * std::f64::consts::PI * y).cos();
    write_obj(&d.join("high.obj"), &mirrored_plane(400, 200, h));
    write_obj(&d.join("low.obj"), &mirrored_plane(4, 2, |_, _| 0.0));
    let (ok, out, err) = bake(d, &["high.obj", "low.obj", "-o", "n.png", "--size", "512", "--samples", "4"]);
    assert!(ok, "{err}");
    assert_eq!(no_hit(&out), 0);
    let eye = [0.0, 0.0, 2.6];
    let size = 256;
    let dense = render(d, "dense", &scene("high.obj", None, size, eye));
    let plain = render(d, "plain", &scene("low.obj", None, size, eye));
    let mapped = render(d, "mapped", &scene("low.obj", Some(("n.png", "mikktspace")), size, eye));
    let half = |img: &image::RgbImage, right: bool| image::imageops::crop_imm(img, if right { size / 2 + 8 } else { 8 }, size / 4, size / 2 - 16, size / 2).to_image();
    for right in [false, true] {
        let (without, with) = (flip(&half(&dense, right), &half(&plain, right)), flip(&half(&dense, right), &half(&mapped, right)));
        eprintln!("{} half: FLIP plain {without:.4}, mapped {with:.4}", if right { "mirrored" } else { "left" });
        assert!(with < 0.4 * without, "right half {right}: {with:.4} vs {without:.4}");
    }
}
