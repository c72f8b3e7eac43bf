//! The analytic surfaces of the `tangents` chart, in f64: the unit sphere and a torus, each
//! with its exact parametrisation P(u, v) (the one `model::primitives` samples, so a mesh
//! vertex lies on it at its own UV), exact ∂P/∂u, ∂P/∂v and outward normal, a bump height
//! h(u, v) with exact derivatives, and rays meeting the surface for the reference render.
//!
//! The perturbed normal is Blinn's for the height h along N: n' = normalize(N − ∇ₛh), with
//! the surface gradient ∇ₛh = (h_u·(P_v × N) + h_v·(N × P_u)) / (N·(P_u × P_v)) (Mikkelsen
//! 2020, "Surface Gradient Based Bump Mapping"). It needs no tangent frame at all, so it is
//! the ground truth every frame method is measured against.

use std::f64::consts::PI;

use glam::DVec3;

use ashlar::model::{primitives, Mesh};

/// Ring and tube radii of the torus.
const MAJOR: f64 = 1.0;
const MINOR: f64 = 0.4;

/// The two shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// The unit sphere of `primitives::sphere` (poles at v = 0 and 1).
    Sphere,
    /// `primitives::torus` with radii 1 and 0.4 (no singular points).
    Torus,
}

/// P and its exact first derivatives at one (u, v).
#[derive(Clone, Copy, Debug)]
pub struct Point {
    /// Only the tests read it (they differentiate it); the charts need the derivatives.
    #[allow(dead_code)]
    pub p: DVec3,
    pub pu: DVec3,
    pub pv: DVec3,
    /// Unit, outward.
    pub n: DVec3,
}

impl Shape {
    pub const ALL: [Shape; 2] = [Shape::Sphere, Shape::Torus];

    pub fn name(self) -> &'static str {
        match self {
            Self::Sphere => "sphere",
            Self::Torus => "torus",
        }
    }

    /// The mesh at resolution `s`: 2s × s quads, 4s² triangles (the sphere's pole rows
    /// included, half of whose triangles have no area).
    pub fn mesh(self, s: u32) -> Mesh {
        match self {
            Self::Sphere => primitives::sphere(2 * s, s),
            Self::Torus => primitives::torus(2 * s, s, MAJOR as f32, MINOR as f32),
        }
    }

    /// Bumps round u and along v, and amplitude in world units: about square cells of
    /// slopes up to 0.3–0.7 (17–35°), enough to be seen, never folding the surface.
    fn bumps(self) -> (f64, f64, f64) {
        match self {
            Self::Sphere => (8.0, 4.0, 0.05),
            Self::Torus => (12.0, 3.0, 0.035),
        }
    }

    /// P, ∂P/∂u, ∂P/∂v and N at (u, v), exactly as `primitives` lays the shape out.
    pub fn at(self, u: f64, v: f64) -> Point {
        let (sa, ca) = (2.0 * PI * u).sin_cos();
        match self {
            Self::Sphere => {
                // λ = 2πu, φ = (v − ½)π: P = (−cos φ cos λ, sin φ, cos φ sin λ).
                let (sp, cp) = ((v - 0.5) * PI).sin_cos();
                let p = DVec3::new(-cp * ca, sp, cp * sa);
                let pu = 2.0 * PI * DVec3::new(cp * sa, 0.0, cp * ca);
                let pv = PI * DVec3::new(sp * ca, cp, -sp * sa);
                Point { p, pu, pv, n: p }
            }
            Self::Torus => {
                // α = 2πu, β = 2πv: P = ((R + r cos β)(−cos α), r sin β, (R + r cos β) sin α).
                let (sb, cb) = (2.0 * PI * v).sin_cos();
                let ring = MAJOR + MINOR * cb;
                let p = DVec3::new(-ring * ca, MINOR * sb, ring * sa);
                let pu = 2.0 * PI * ring * DVec3::new(sa, 0.0, ca);
                let pv = 2.0 * PI * MINOR * DVec3::new(sb * ca, cb, -sb * sa);
                Point { p, pu, pv, n: DVec3::new(-cb * ca, sb, cb * sa) }
            }
        }
    }

    /// h(u, v) = A·sin(2πku)·sin²(πmv) and its exact ∂h/∂u, ∂h/∂v. The sin² makes h and its
    /// gradient vanish at the sphere's poles, where u has no direction, so h is smooth on
    /// the sphere as well as periodic on the torus.
    pub fn height(self, u: f64, v: f64) -> (f64, f64, f64) {
        let (k, m, a) = self.bumps();
        let (su, cu) = (2.0 * PI * k * u).sin_cos();
        let sv = (PI * m * v).sin();
        (a * su * sv * sv, a * 2.0 * PI * k * cu * sv * sv, a * PI * m * su * (2.0 * PI * m * v).sin())
    }

    /// The exact perturbed normal n' at (u, v) (see the module note); N itself where the
    /// parametrisation is singular (the sphere's poles), where the gradient is zero anyway.
    pub fn perturbed(self, u: f64, v: f64) -> DVec3 {
        let s = self.at(u, v);
        let (_, hu, hv) = self.height(u, v);
        let det = s.n.dot(s.pu.cross(s.pv));
        if det.abs() < 1e-12 {
            return s.n;
        }
        let grad = (hu * s.pv.cross(s.n) + hv * s.n.cross(s.pu)) / det;
        (s.n - grad).normalize()
    }

    /// The (u, v) of a point on the surface.
    pub fn uv_of(self, p: DVec3) -> (f64, f64) {
        let u = (p.z.atan2(-p.x) / (2.0 * PI)).rem_euclid(1.0);
        match self {
            Self::Sphere => (u, p.y.clamp(-1.0, 1.0).asin() / PI + 0.5),
            Self::Torus => {
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                (u, (p.y.atan2(rho - MAJOR) / (2.0 * PI)).rem_euclid(1.0))
            }
        }
    }

    /// Where the unit ray `d` from `eye` first meets the surface.
    pub fn hit(self, eye: DVec3, d: DVec3) -> Option<DVec3> {
        match self {
            Self::Sphere => {
                let b = eye.dot(d);
                let disc = b * b - (eye.length_squared() - 1.0);
                (disc >= 0.0 && -b - disc.sqrt() > 0.0).then(|| eye + d * (-b - disc.sqrt()))
            }
            Self::Torus => {
                // Sphere tracing the exact distance: it never steps past the first surface.
                let sdf = |p: DVec3| DVec3::new((p.x * p.x + p.z * p.z).sqrt() - MAJOR, p.y, 0.0).length() - MINOR;
                let mut t = 0.0;
                for _ in 0..512 {
                    let dist = sdf(eye + d * t);
                    if dist < 1e-10 {
                        return Some(eye + d * t);
                    }
                    t += dist;
                    if t > 100.0 {
                        break;
                    }
                }
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact derivatives agree with central differences, N is unit and outward-facing
    /// with (P_u, P_v, N) right-handed, and (u, v) round-trips through the position.
    #[test]
    fn derivatives_normals_and_uvs_are_exact() {
        let e = 1e-6;
        for shape in Shape::ALL {
            for &(u, v) in &[(0.1, 0.3), (0.37, 0.55), (0.8, 0.9), (0.6, 0.15)] {
                let s = shape.at(u, v);
                let du = (shape.at(u + e, v).p - shape.at(u - e, v).p) / (2.0 * e);
                let dv = (shape.at(u, v + e).p - shape.at(u, v - e).p) / (2.0 * e);
                assert!((du - s.pu).length() < 1e-6 && (dv - s.pv).length() < 1e-6, "{shape:?} at ({u}, {v})");
                assert!((s.n.length() - 1.0).abs() < 1e-12 && s.pu.cross(s.pv).dot(s.n) > 0.0);
                let (h, hu, hv) = shape.height(u, v);
                let fd = |du: f64, dv: f64| (shape.height(u + du, v + dv).0 - shape.height(u - du, v - dv).0) / (2.0 * e);
                assert!((fd(e, 0.0) - hu).abs() < 1e-6 && (fd(0.0, e) - hv).abs() < 1e-6 && h.is_finite());
                let (uu, vv) = shape.uv_of(s.p);
                assert!((uu - u).abs() < 1e-9 && (vv - v).abs() < 1e-9, "{shape:?}: ({uu}, {vv}) for ({u}, {v})");
                let hit = shape.hit(s.p + 0.3 * s.n, -s.n).unwrap();
                assert!((hit - s.p).length() < 1e-6, "{shape:?}: ray along −N hits {hit} not {}", s.p);
            }
        }
    }

    /// Where h rises towards +u, n' leans towards −∂P/∂u; at the poles it is the normal.
    #[test]
    fn perturbed_normal_leans_away_from_the_slope() {
        for shape in Shape::ALL {
            let (u, v) = (0.0, 0.37);
            let (_, hu, _) = shape.height(u, v);
            let n = shape.perturbed(u, v);
            assert!(hu > 0.0 && n.dot(shape.at(u, v).pu) < 0.0 && (n.length() - 1.0).abs() < 1e-12);
        }
        assert_eq!(Shape::Sphere.perturbed(0.3, 0.0), Shape::Sphere.at(0.3, 0.0).n);
    }
}
