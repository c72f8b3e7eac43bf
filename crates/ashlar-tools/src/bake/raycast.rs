//! Rays against the dense mesh: an 8-wide compressed BVH (obvhs's CWBVH, built by PLOC on
//! all cores) over HIGH's triangles, and the nearest hit along a line both ways from a point.
//!
//! obvhs's own triangle test is not watertight (its note says so): a ray through an edge
//! shared by two triangles can miss both. The baker's rays start on LOW's surface, and when
//! LOW and HIGH coincide they pass exactly through HIGH's edges and vertices, so the test here
//! is our own, in f64, with a sliver of slack on the barycentrics.

use std::time::Duration;

use glam::DVec3;
use glam_bvh::Vec3A;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

use ashlar::model::Mesh;

/// Barycentric slack: a point this far (relative) outside a triangle still hits it, so the
/// edges shared by two triangles are covered by one or both, never neither.
const SLACK: f64 = 1e-7;

/// A hit on HIGH.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// HIGH's triangle.
    pub tri: u32,
    /// Barycentrics on it.
    pub w: [f64; 3],
    /// Signed distance from the query point along the query direction.
    pub t: f64,
}

/// HIGH's triangles and their BVH.
pub struct Caster<'a> {
    mesh: &'a Mesh,
    bvh: CwBvh,
    /// How far before the segment a ray starts: beyond obvhs's 1e-4 blind zone.
    lead: f64,
    /// The build time, for the report and the bench.
    pub build_time: Duration,
}

fn v3a(p: [f32; 3]) -> Vec3A {
    Vec3A::new(p[0], p[1], p[2])
}

fn d3(p: [f32; 3]) -> DVec3 {
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

impl<'a> Caster<'a> {
    /// Builds the BVH over `mesh`'s triangles.
    pub fn new(mesh: &'a Mesh) -> Self {
        let t = std::time::Instant::now();
        let tris: Vec<Triangle> = mesh
            .indices
            .chunks_exact(3)
            .map(|c| Triangle { v0: v3a(mesh.positions[c[0] as usize]), v1: v3a(mesh.positions[c[1] as usize]), v2: v3a(mesh.positions[c[2] as usize]) })
            .collect();
        let mut core = Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut core);
        Self { mesh, bvh, lead: 1e-3, build_time: t.elapsed() }
    }

    fn corners(&self, tri: usize) -> [DVec3; 3] {
        let i = &self.mesh.indices[tri * 3..tri * 3 + 3];
        [d3(self.mesh.positions[i[0] as usize]), d3(self.mesh.positions[i[1] as usize]), d3(self.mesh.positions[i[2] as usize])]
    }

    /// Möller–Trumbore in f64 with [`SLACK`]: (t, barycentrics) or None.
    fn intersect(&self, tri: usize, o: DVec3, d: DVec3) -> Option<(f64, [f64; 3])> {
        let [a, b, c] = self.corners(tri);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-300 {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - a;
        let u = s.dot(p) * inv;
        let q = s.cross(e1);
        let v = d.dot(q) * inv;
        if u < -SLACK || v < -SLACK || u + v > 1.0 + SLACK {
            return None;
        }
        Some((e2.dot(q) * inv, [1.0 - u - v, u, v]))
    }

    /// The hit nearest to `p` on the segment through it along `n` (unit), from −`max` to
    /// `max`; a surface through `p` itself counts (distance 0). The sign of [`Hit::t`] says
    /// which side.
    ///
    /// One ray visits every leaf along the whole segment (obvhs's any-hit traversal) and our
    /// test keeps the nearest. Its closest-hit traversal cannot do this: it orders hits by
    /// distance from the ray's origin, not from `p`, and its box test drops everything within
    /// 1e-4 of the origin (`cwbvh::node::EPSILON`), which lost hits on surfaces that coincide.
    /// So the ray starts `Caster::lead` before the segment.
    pub fn nearest(&self, p: DVec3, n: DVec3, max: f64) -> Option<Hit> {
        let lead = self.lead;
        let o = p - n * (max + lead);
        // `+ 0.0` turns −0 into +0: obvhs picks a box's near side by `d < 0` but inverts −0 to
        // a negative number, so a ray with a −0 component (a plane's normal) missed everything.
        let d = Vec3A::new(n.x as f32 + 0.0, n.y as f32 + 0.0, n.z as f32 + 0.0);
        let ray = Ray::new(Vec3A::new(o.x as f32, o.y as f32, o.z as f32), d, 0.0, (2.0 * max + 2.0 * lead) as f32);
        let mut best: Option<Hit> = None;
        self.bvh.ray_traverse_anyhit(ray, |_, id| {
            let tri = self.bvh.primitive_indices[id] as usize;
            if let Some((t, w)) = self.intersect(tri, o, n) {
                let s = t - max - lead;
                if s.abs() <= max && best.is_none_or(|b| s.abs() < b.t.abs()) {
                    best = Some(Hit { tri: tri as u32, w, t: s });
                }
            }
        });
        best
    }

    /// HIGH's interpolated, normalised vertex normal at a hit (its geometric normal where
    /// the vertex normals cancel).
    pub fn normal(&self, hit: &Hit) -> DVec3 {
        let tri = hit.tri as usize;
        let i = &self.mesh.indices[tri * 3..tri * 3 + 3];
        let n = (0..3).map(|k| d3(self.mesh.normals[i[k] as usize]) * hit.w[k]).sum::<DVec3>();
        n.try_normalize().unwrap_or_else(|| {
            let [a, b, c] = self.corners(tri);
            (b - a).cross(c - a).normalize_or(DVec3::Z)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense_torus::DenseTorus;

    /// Points on the exact surface, cast along its exact normal, all find the mesh within a
    /// small fraction of the displacement, from either side.
    #[test]
    fn rays_from_the_surface_always_hit_the_mesh_that_samples_it() {
        let torus = DenseTorus::with_triangles(200_000);
        let mesh = torus.mesh();
        let caster = Caster::new(&mesh);
        let mut misses = Vec::new();
        let n = 20_000;
        for k in 0..n {
            let (u, v) = (((k as f64) * 0.754_877_666).fract(), ((k as f64) * 0.569_840_29).fract());
            let (p, d) = (DVec3::from(torus.position(u, v)), DVec3::from(torus.normal(u, v)));
            for side in [-1.0, 1.0] {
                let o = p + d * side * 0.01;
                match caster.nearest(o, d, 0.05) {
                    Some(h) if (h.t + side * 0.01).abs() < 2e-3 => {}
                    other => misses.push((u, v, side, other.map(|h| h.t))),
                }
            }
        }
        assert!(misses.is_empty(), "{} of {} missed, e.g. {:?}", misses.len(), 2 * n, &misses[..misses.len().min(5)]);
    }
}
