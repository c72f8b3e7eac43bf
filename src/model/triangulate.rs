//! Polygons into triangles. A convex polygon becomes the fan (a,b,c), (a,c,d), ... in the
//! seed's order; a concave or non-planar one is projected onto its best-fit plane (Newell's
//! normal) and ear-clipped, so every triangle stays inside the polygon.

use glam::DVec3;

#[derive(Clone, Debug, Default)]
/// The triangles of a run of polygons.
pub struct Triangulation {
    /// Corner indices, three per triangle.
    pub triangles: Vec<[u32; 3]>,
    /// Index of the first triangle of each polygon (len = polygons + 1).
    pub polygon_first: Vec<u32>,
    /// Polygons (by index) that ear-clipping could not handle, e.g. self-intersecting ones;
    /// they were fanned.
    pub fanned_fallbacks: Vec<usize>,
}

/// Fans convex polygons in the seed's order and ear-clips the rest (on Newell's plane).
pub fn triangulate<'a>(positions: &[[f32; 3]], polygons: impl Iterator<Item = &'a [u32]>) -> Triangulation {
    let mut t = Triangulation::default();
    let mut scratch = Scratch::default();
    for (i, poly) in polygons.enumerate() {
        t.polygon_first.push(t.triangles.len() as u32);
        if !polygon(positions, poly, &mut t.triangles, &mut scratch) {
            t.fanned_fallbacks.push(i);
        }
    }
    t.polygon_first.push(t.triangles.len() as u32);
    t
}

fn fan(poly: &[u32], out: &mut Vec<[u32; 3]>) {
    for k in 1..poly.len().saturating_sub(1) {
        out.push([poly[0], poly[k], poly[k + 1]]);
    }
}

/// Buffers reused from polygon to polygon: a million quads should not mean a million allocations.
#[derive(Default)]
struct Scratch {
    pts: Vec<DVec3>,
    p2: Vec<[f64; 2]>,
    flat: Vec<f64>,
}

/// Appends the triangles of one polygon; false when it had to fall back to a fan.
fn polygon(positions: &[[f32; 3]], poly: &[u32], out: &mut Vec<[u32; 3]>, scratch: &mut Scratch) -> bool {
    if poly.len() <= 3 {
        fan(poly, out);
        return true;
    }
    let Scratch { pts, p2, flat } = scratch;
    // f64 and centred: large coordinates (issue-319's are ~8000) keep their precision.
    pts.clear();
    pts.extend(poly.iter().map(|&i| DVec3::from(positions[i as usize].map(f64::from))));
    let centre = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let mut normal = DVec3::ZERO;
    for (k, p) in pts.iter().enumerate() {
        let (a, b) = (*p - centre, pts[(k + 1) % pts.len()] - centre);
        normal += a.cross(b);
    }
    let Some(n) = normal.try_normalize() else {
        fan(poly, out); // no area: nothing to get wrong
        return true;
    };
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    p2.clear();
    p2.extend(pts.iter().map(|p| [(*p - centre).dot(u), (*p - centre).dot(v)]));
    // The winding is counter-clockwise about `n`, so a convex polygon turns left at every corner.
    // A turn counts as left unless it is more negative than f32 rounding of the coordinates
    // can make it: each coordinate was rounded by up to |x|·2⁻²⁴, which moves a projected
    // point by up to √3 times that, and a corner's cross product e1×e2 by up to
    // 2·√3·δ·(|e1| + |e2|). Anything inside that band is a straight corner written in f32.
    let delta = pts.iter().map(|p| p.abs().max_element()).fold(0.0, f64::max) * f64::from(f32::EPSILON) * 0.5;
    let turns_left = (0..p2.len()).all(|k| {
        let (a, b, c) = (p2[k], p2[(k + 1) % p2.len()], p2[(k + 2) % p2.len()]);
        let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        let tolerance = 2.0 * 3f64.sqrt() * delta * (e1[0].hypot(e1[1]) + e2[0].hypot(e2[1]));
        cross >= -tolerance
    });
    if turns_left {
        fan(poly, out);
        return true;
    }
    flat.clear();
    flat.extend(p2.iter().flatten());
    match earcutr::earcut(&flat[..], &[], 2) {
        Ok(idx) if idx.len() == 3 * (poly.len() - 2) => {
            for t in idx.chunks_exact(3) {
                let (a, b, c) = (p2[t[0]], p2[t[1]], p2[t[2]]);
                let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                // Keep the polygon's own winding, whatever order earcut emits.
                if area >= 0.0 {
                    out.push([poly[t[0]], poly[t[1]], poly[t[2]]]);
                } else {
                    out.push([poly[t[0]], poly[t[2]], poly[t[1]]]);
                }
            }
            true
        }
        _ => {
            fan(poly, out);
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convex_quad_keeps_fan_order() {
        let p = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
        let t = triangulate(&p, [&[0u32, 1, 2, 3][..]].into_iter());
        assert_eq!(t.triangles, [[0, 1, 2], [0, 2, 3]]);
    }

    /// A regular `n`-gon of radius `r` about `(cx, 0, cz)` in the XZ plane, counter-clockwise
    /// seen from +Y, in f32; `inward` pulls vertex 1 towards the centre by that fraction.
    fn ngon(n: usize, r: f64, cx: f64, cz: f64, inward: f64) -> Vec<[f32; 3]> {
        (0..n)
            .map(|k| {
                let a = -(k as f64) / n as f64 * std::f64::consts::TAU;
                let rr = if k == 1 { r * (1.0 - inward) } else { r };
                [(cx + rr * a.cos()) as f32, 0.0, (cz + rr * a.sin()) as f32]
            })
            .collect()
    }

    #[test]
    fn a_convex_72_gon_with_f32_noise_is_fanned_in_the_seeds_order() {
        // Vertex 1 put on the chord of its neighbours, 100 units from the origin: in f32 it
        // lands one ulp inside, a turn of sine -3.5e-4 that rounding alone made. Convex.
        let sagitta = 1.0 - (std::f64::consts::PI / 36.0).cos();
        let p = ngon(72, 0.5, 100.0, 50.0, sagitta * 1.003);
        let idx: Vec<u32> = (0..72).collect();
        let t = triangulate(&p, [&idx[..]].into_iter());
        let fan: Vec<[u32; 3]> = (1..71).map(|k| [0, k, k + 1]).collect();
        assert_eq!(t.triangles, fan);
        // Pulled in for real (a clearly reflex corner), it is ear-clipped.
        let p = ngon(72, 0.5, 100.0, 50.0, 0.2);
        let t = triangulate(&p, [&idx[..]].into_iter());
        assert_eq!(t.triangles.len(), 70);
        assert_ne!(t.triangles, fan);
        assert!(t.fanned_fallbacks.is_empty());
    }

    #[test]
    fn concave_arrow_is_ear_clipped_inside() {
        // A chevron whose fan from vertex 0 would cross outside.
        let p = [[0.0, 0.0, 0.0], [2.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.5, 1.0, 0.0]];
        let t = triangulate(&p, [&[0u32, 1, 2, 3][..]].into_iter());
        assert_eq!(t.triangles.len(), 2);
        assert!(t.fanned_fallbacks.is_empty());
        // The reflex vertex 3 must be in both triangles (the only valid split is 1-3).
        assert!(t.triangles.iter().all(|tri| tri.contains(&3) && tri.contains(&1)), "{:?}", t.triangles);
    }
}
