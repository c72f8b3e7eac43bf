//! `terrain_lod.rs`'s tests: refinement, culling, skirts against the gaps between levels.

use std::sync::Arc;
use std::time::Instant;

use super::*;
use crate::model::terrain::{Resolution, TerrainNormals};

fn terrain(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Terrain {
    let values = (0..w * h).map(|k| f(k % w, k / w)).collect();
    let field = HeightField { width: w, height: h, values: Arc::new(values) };
    Terrain { source: "test".into(), field, size: [100.0, 100.0 * (h - 1) as f32 / (w - 1) as f32], height_scale: 20.0, resolution: Resolution::Auto, normals: TerrainNormals::Central, pixel_error: 1.0, skirts: true, tessellated: false }
}

fn bumpy(w: u32, h: u32) -> Terrain {
    terrain(w, h, |x, z| {
        let (x, z) = (x as f32, z as f32);
        0.5 + 0.2 * (x * 0.071).sin() * (z * 0.053).cos() + 0.04 * (x * 0.31 + z * 0.17).sin() + 0.002 * (x * 1.3).sin() * (z * 0.9).sin()
    })
}

fn view(eye: Vec3, target: Vec3) -> LodCamera {
    let camera = Camera { eye, target, up: Vec3::Y, fov_y: 45.0, near: 0.1, far: 1000.0 };
    LodCamera::new(&camera, [800, 600])
}

#[test]
fn a_flat_field_is_one_coarsest_patch_with_no_error() {
    let t = terrain(300, 200, |_, _| 0.25);
    let tree = LodTree::new(&t);
    let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &view(Vec3::new(0.0, 10.0, 60.0), Vec3::ZERO), 1.0);
    assert_eq!(stats.patches, 1, "{stats:?}");
    assert_eq!(stats.max_error_px, 0.0);
    assert_eq!(stats.skirt_triangles, 0, "the root's sides are all the field's border");
    assert_eq!(stats.triangles, mesh.indices.len() / 3);
    assert_eq!(stats.full_triangles, 299 * 199 * 2);
    // The root: level 4 (32 · 16 = 512 ≥ 299), spacing 16, clipped at the last texel.
    let xs: FxHashSet<u32> = mesh.positions.iter().map(|p| p[0].to_bits()).collect();
    assert_eq!(xs.len(), lattice(0, 299, 16).count());
    assert!(mesh.positions.iter().any(|p| p[0] == 50.0) && mesh.positions.iter().all(|p| p[1] == 5.0));
}

#[test]
fn a_tiny_pixel_error_close_up_draws_the_full_resolution() {
    let t = bumpy(150, 97); // non-square, not 2^n + 1
    let tree = LodTree::new(&t);
    let cam = view(Vec3::new(0.0, 120.0, 0.1), Vec3::ZERO);
    let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &cam, 1e-4);
    assert_eq!(stats.culled, 0, "{stats:?}");
    assert_eq!((stats.triangles - stats.skirt_triangles) as u64, stats.full_triangles, "{stats:?}");
    assert_eq!(stats.max_error_px, 0.0, "leaves have no error");
    assert_eq!(stats.skirt_triangles, 0, "all neighbours at one level share their edges");
    // Every texel is a vertex, at its exact height.
    let mut seen = FxHashSet::default();
    for p in &mesh.positions {
        seen.insert((p[0].to_bits(), p[2].to_bits()));
    }
    assert_eq!(seen.len(), 150 * 97);
    let (p, _) = t.grid_point(149, 96, 150, 97);
    assert!(mesh.positions.iter().any(|q| q[0] == p[0] && q[2] == p[2] && (q[1] - p[1]).abs() <= 1e-5));
}

#[test]
fn every_drawn_patch_is_under_the_pixel_error_or_a_leaf() {
    let t = bumpy(513, 401);
    let tree = LodTree::new(&t);
    let mut leaves = false;
    for (eye, pe) in [(Vec3::new(0.0, 25.0, 110.0), 1.0), (Vec3::new(-110.0, 12.0, 10.0), 1.0), (Vec3::new(10.0, 60.0, 90.0), 4.0)] {
        let sel = tree.choose(&t, Mat4::IDENTITY, &view(eye, Vec3::ZERO), pe);
        let levels: FxHashSet<usize> = sel.picks.iter().map(|p| p.level).collect();
        assert!(levels.len() >= 2, "{eye}: a mix of levels, got {levels:?}");
        leaves |= levels.contains(&0);
        for p in &sel.picks {
            assert!(p.error_px <= pe || p.level == 0, "{eye}: {p:?}");
        }
        let max = sel.picks.iter().map(|p| p.error_px).fold(0.0, f32::max);
        assert_eq!(max, sel.max_error_px);
    }
    assert!(leaves, "some view refines to the leaves");
    // Monotone errors.
    for l in 1..tree.levels.len() {
        for iz in 0..tree.levels[l - 1].nz {
            for ix in 0..tree.levels[l - 1].nx {
                assert!(tree.node(l, ix / 2, iz / 2).error >= tree.node(l - 1, ix, iz).error);
            }
        }
    }
}

#[test]
fn the_model_transform_moves_and_scales_what_is_refined() {
    let t = bumpy(257, 257);
    let tree = LodTree::new(&t);
    let cam = view(Vec3::new(0.0, 30.0, 80.0), Vec3::ZERO);
    let (_, near) = tree.select(&t, Mat4::IDENTITY, &cam, 1.0);
    let (_, far) = tree.select(&t, Mat4::from_translation(Vec3::new(0.0, 0.0, -300.0)), &cam, 1.0);
    let (_, tall) = tree.select(&t, Mat4::from_scale(Vec3::new(1.0, 4.0, 1.0)), &cam, 1.0);
    assert!(far.triangles < near.triangles && tall.triangles > near.triangles, "{near:?} {far:?} {tall:?}");
}

#[test]
fn culling_drops_what_is_behind_the_camera() {
    let t = bumpy(513, 513);
    let tree = LodTree::new(&t);
    // At the +x edge looking away: nothing to draw.
    let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &view(Vec3::new(60.0, 12.0, 0.0), Vec3::new(120.0, 12.0, 0.0)), 1.0);
    assert_eq!((stats.patches, stats.triangles, mesh.indices.len()), (0, 0, 0));
    assert!(stats.culled >= 1);
    // In the middle looking +x: the half behind is culled, what is drawn is in front.
    let cam = view(Vec3::new(0.0, 15.0, 0.0), Vec3::new(50.0, 5.0, 0.0));
    let sel = tree.choose(&t, Mat4::IDENTITY, &cam, 1.0);
    assert!(sel.culled > 0 && !sel.picks.is_empty());
    for p in &sel.picks {
        let s = tree.span(p.level, p.ix, p.iz);
        assert!(tree.xz(&t, s.x1, 0).0 >= 0.0, "{p:?} is behind the eye");
    }
    let all = tree.choose(&t, Mat4::IDENTITY, &view(Vec3::new(-200.0, 150.0, 0.0), Vec3::ZERO), 1.0);
    assert_eq!(all.culled, 0);
}

/// The height (normalised) of a patch's surface at texel `t` along its side: linear
/// between the side's lattice vertices.
fn side_height(tree: &LodTree, t: &Terrain, p: &Pick, side: usize, at: u32) -> f64 {
    let s = tree.span(p.level, p.ix, p.iz);
    let h = |x: u32, z: u32| t.field.at(x as i64, z as i64) as f64;
    let (c, r, f) = match side {
        LEFT | RIGHT => cell(at, s.z0, s.z1, p.level as u32),
        _ => cell(at, s.x0, s.x1, p.level as u32),
    };
    let f = f as f64;
    match side {
        LEFT | RIGHT => {
            let x = if side == LEFT { s.x0 } else { s.x1 };
            h(x, c) + f * (h(x, r) - h(x, c))
        }
        _ => {
            let z = if side == TOP { s.z0 } else { s.z1 };
            h(c, z) + f * (h(r, z) - h(c, z))
        }
    }
}

/// A pick's skirt depth at texel `at` along its side: linear between its vertices' depths.
fn skirt_at(tree: &LodTree, t: &Terrain, p: &Pick, side: usize, at: u32, coarser: Option<usize>) -> f64 {
    let s = tree.span(p.level, p.ix, p.iz);
    let (c, r, f) = match side {
        LEFT | RIGHT => cell(at, s.z0, s.z1, p.level as u32),
        _ => cell(at, s.x0, s.x1, p.level as u32),
    };
    let (dc, dr) = (tree.skirt_depth(t, p, side, c, coarser) as f64, tree.skirt_depth(t, p, side, r, coarser) as f64);
    dc + f as f64 * (dr - dc)
}

#[test]
fn skirts_cover_every_gap_between_levels() {
    let t = bumpy(401, 333);
    let tree = LodTree::new(&t);
    let hs = t.height_scale as f64;
    let (mut pairs, mut worst) = (0, 0.0f64);
    for eye in [Vec3::new(0.0, 14.0, 52.0), Vec3::new(-45.0, 11.0, -30.0), Vec3::new(20.0, 40.0, 20.0)] {
        let sel = tree.choose(&t, Mat4::IDENTITY, &view(eye, Vec3::new(0.0, 8.0, 0.0)), 4.0);
        let drawn: FxHashSet<(usize, u32, u32)> = sel.picks.iter().map(|p| (p.level, p.ix, p.iz)).collect();
        for a in &sel.picks {
            for b in &sel.picks {
                if a.level == b.level {
                    continue;
                }
                let (sa, sb) = (tree.span(a.level, a.ix, a.iz), tree.span(b.level, b.ix, b.iz));
                // b right of a (shared x), or b below a (shared z); the other orders come
                // with the pair swapped.
                let shared = if sa.x1 == sb.x0 && sa.z0.max(sb.z0) < sa.z1.min(sb.z1) {
                    Some((RIGHT, LEFT, sa.z0.max(sb.z0), sa.z1.min(sb.z1)))
                } else if sa.z1 == sb.z0 && sa.x0.max(sb.x0) < sa.x1.min(sb.x1) {
                    Some((BOTTOM, TOP, sa.x0.max(sb.x0), sa.x1.min(sb.x1)))
                } else {
                    None
                };
                let Some((ea, eb, from, to)) = shared else { continue };
                pairs += 1;
                for at in from..=to {
                    let (ha, hb) = (side_height(&tree, &t, a, ea, at), side_height(&tree, &t, b, eb, at));
                    let gap = (ha - hb).abs() * hs;
                    worst = worst.max(gap);
                    // The higher edge's skirt covers the gap.
                    let (p, side) = if ha >= hb { (a, ea) } else { (b, eb) };
                    // As `select` hangs it (the coarser neighbour known), and the bound it
                    // falls back on.
                    let exact = skirt_at(&tree, &t, p, side, at, tree.coarser_across(&drawn, p, side));
                    let bound = skirt_at(&tree, &t, p, side, at, None);
                    assert!(gap <= exact + 1e-6 && exact <= bound + 1e-6, "{a:?} / {b:?} at {at}: gap {gap}, {p:?}'s skirt {exact}, bound {bound} (side {side})");
                }
            }
        }
    }
    assert!(pairs > 0 && worst > 1e-3, "the views must meet levels with real gaps: {pairs} pairs, worst {worst}");
}

#[test]
fn skirts_hang_from_interior_sides_only() {
    let t = bumpy(257, 257);
    let tree = LodTree::new(&t);
    let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &view(Vec3::new(0.0, 10.0, 45.0), Vec3::ZERO), 2.0);
    assert!(stats.skirt_triangles > 0, "{stats:?}");
    let patch_tris = stats.triangles - stats.skirt_triangles;
    // Surface triangles face up; skirt triangles are vertical and never on the border.
    let mut vertical = 0;
    for tri in mesh.indices.chunks(3) {
        let p: [Vec3; 3] = std::array::from_fn(|i| Vec3::from(mesh.positions[tri[i] as usize]));
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        if n.y.abs() > 1e-6 * n.length() {
            assert!(n.y > 0.0, "surface triangles face up: {p:?}");
            continue;
        }
        vertical += 1;
        let centre = (p[0] + p[1] + p[2]) / 3.0;
        assert!(centre.x.abs() < 50.0 - 1e-4 && centre.z.abs() < 50.0 - 1e-4, "a skirt on the border: {p:?}");
    }
    assert_eq!(vertical, stats.skirt_triangles);
    assert_eq!(patch_tris % 2, 0);
}

#[test]
fn small_spiky_and_from_below() {
    // 2 × 2: one leaf, two triangles.
    let t = terrain(2, 2, |x, z| (x + z) as f32 * 0.5);
    let tree = LodTree::new(&t);
    let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &view(Vec3::new(0.0, 50.0, 100.0), Vec3::ZERO), 1.0);
    assert_eq!((stats.patches, stats.triangles, stats.full_triangles, mesh.positions.len()), (1, 2, 2, 4));
    // A single spike: refined around it (its texel drawn at its height), coarse elsewhere.
    let t = terrain(1025, 1025, |x, z| if (x, z) == (512, 512) { 1.0 } else { 0.0 });
    let tree = LodTree::new(&t);
    let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &view(Vec3::new(0.0, 40.0, 80.0), Vec3::ZERO), 1.0);
    assert!(mesh.positions.iter().any(|p| p == &[0.0, 20.0, 0.0]), "{stats:?}");
    assert!((stats.triangles as u64) < stats.full_triangles / 4, "{stats:?}");
    // The camera below the surface still selects (the error does not care which side).
    let (_, below) = tree.select(&t, Mat4::IDENTITY, &view(Vec3::new(0.0, -10.0, 30.0), Vec3::new(0.0, 0.0, 0.0)), 1.0);
    assert!(below.patches > 0 && below.max_error_px <= 1.0, "{below:?}");
}

#[test]
fn a_4096_field_builds_and_selects() {
    let n = 4096;
    let t0 = Instant::now();
    let t = terrain(n, n, |x, z| {
        let (x, z) = (x as f32 / 64.0, z as f32 / 64.0);
        0.5 + 0.25 * (x * 0.9).sin() * (z * 0.7).cos() + 0.1 * (x * 3.1 + z * 1.7).sin() + 0.02 * (x * 17.0).sin() * (z * 13.0).cos()
    });
    let made = t0.elapsed();
    let t1 = Instant::now();
    let tree = LodTree::new(&t);
    let built = t1.elapsed();
    let cam = view(Vec3::new(0.0, 25.0, 60.0), Vec3::new(0.0, 5.0, 0.0));
    for pe in [1.0, 4.0] {
        let t2 = Instant::now();
        let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &cam, pe);
        let selected = t2.elapsed();
        println!(
            "4096²: field {made:?}, LodTree::new {built:?}, select at {pe} px {selected:?}: {stats:?}, {:.2} % of the full grid, {} vertices",
            100.0 * stats.triangles as f64 / stats.full_triangles as f64,
            mesh.positions.len()
        );
        assert!(stats.max_error_px <= pe);
        assert!((stats.triangles as u64) < stats.full_triangles / 4);
    }
}

/// Figures for the report: the noise terrain (4096², 7 octaves), framed by the
/// default 3/4 camera at 800 × 600. `cargo test --release --lib noise_4096 -- --ignored --nocapture`.
#[test]
#[ignore = "slow figures, not a check"]
fn noise_4096_figures() {
    use crate::model::noise::{Interp, Noise};
    use crate::model::Bounds;
    let noise = Noise { octaves: 7, seed: 3, ..Noise::new(2, 8, Interp::Quintic) };
    let t0 = Instant::now();
    let field = HeightField::from_noise(&noise, 4096).unwrap();
    let made = t0.elapsed();
    let t = Terrain { source: "noise".into(), field, size: [100.0, 100.0], height_scale: 20.0, resolution: Resolution::Auto, normals: TerrainNormals::Central, pixel_error: 1.0, skirts: true, tessellated: false };
    let t1 = Instant::now();
    let tree = LodTree::new(&t);
    println!("noise 4096²: field {made:?}, LodTree::new {:?}", t1.elapsed());
    let framed = Camera::framing(Bounds { min: Vec3::new(-50.0, 0.0, -50.0), max: Vec3::new(50.0, 20.0, 50.0) }, 45.0, 800.0 / 600.0);
    let low = Camera { eye: Vec3::new(0.0, 15.0, 45.0), target: Vec3::new(0.0, 8.0, 0.0), near: 0.05, far: 500.0, ..framed };
    for (name, cam) in [("framed", framed), ("low", low)] {
        for pe in [0.5, 1.0, 2.0, 4.0, 8.0] {
            let t2 = Instant::now();
            let (mesh, stats) = tree.select(&t, Mat4::IDENTITY, &LodCamera::new(&cam, [800, 600]), pe);
            println!(
                "  {name} view, {pe} px: {stats:?} ({:.2} % of the full grid, {} vertices, select {:?})",
                100.0 * stats.triangles as f64 / stats.full_triangles as f64,
                mesh.positions.len(),
                t2.elapsed()
            );
        }
    }
}
