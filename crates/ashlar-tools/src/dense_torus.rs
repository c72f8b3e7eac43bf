//! A dense, bumpy torus: the demo mesh that `ashlar simplify` reduces. It is a torus around +Y
//! (major radius 1, minor radius 0.35) displaced along its base normal by fractal value noise
//! ([`Noise`]) evaluated at the undisplaced point in 3D, so the bumps have no seam where the
//! texture coordinates wrap.
//!
//! With u the angle θ = 2πu around the major circle and v the angle φ = 2πv around the minor:
//! base point B(u, v) = ((R + r cos φ) cos θ, r sin φ, (R + r cos φ) sin θ), base normal
//! n(u, v) = (cos φ cos θ, sin φ, cos φ sin θ), and the surface is P = B + h(B)·n with
//! h = amplitude · (N(B·FREQUENCY + OFFSET) − ½). Outward is ∂P/∂v × ∂P/∂u.

use rayon::prelude::*;

use ashlar::model::Material;
use ashlar::model::Mesh;
use ashlar::model::noise::{Interp, Noise};

/// Major radius R.
pub const MAJOR_RADIUS: f64 = 1.0;
/// Minor radius r.
pub const MINOR_RADIUS: f64 = 0.35;
/// Noise lattice cells per world unit (the first octave's).
pub const FREQUENCY: f64 = 4.0;
/// Added to the lattice coordinate, so the torus does not sit on the lattice's origin.
const OFFSET: f64 = 8.5;
/// The lattice period: the torus spans ±1.35 world units, about 11 cells of the first octave
/// and 43 of the third, well inside 64, so no bump repeats.
const PERIOD: u32 = 64;
/// Step in u and v for the central differences of [`DenseTorus::normal`]. The highest octave's
/// features are about 1/16 world unit, some 1/(16 · 2π · 1.35) ≈ 0.007 in u; a step of 1e-6 is
/// far below that (truncation error ~1e-12) and far above f64 rounding of P (~1e-16 / 1e-6).
const STEP: f64 = 1e-6;

/// The torus and its displacement; [`DenseTorus::mesh`] samples it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseTorus {
    /// Cells around the major circle (M, along u).
    pub major_segments: u32,
    /// Cells around the minor circle (m, along v).
    pub minor_segments: u32,
    /// Peak-to-peak height of the displacement, world units (h ∈ ±amplitude/2).
    pub amplitude: f64,
    /// Octaves of the fractal noise.
    pub octaves: u32,
    /// Seed of the noise.
    pub seed: u32,
}

impl Default for DenseTorus {
    /// 96 × 32 cells, amplitude 0.06 (visible bumps, no self-intersection), 3 octaves, seed 0.
    fn default() -> Self {
        Self { major_segments: 96, minor_segments: 32, amplitude: 0.06, octaves: 3, seed: 0 }
    }
}

impl DenseTorus {
    /// About `triangles` triangles (2·M·m) with M ≈ (R/r)·m, so cells are about square in world
    /// units at the tube's centre line; at least 3 × 3 cells. Other fields as [`Default`].
    pub fn with_triangles(triangles: usize) -> Self {
        let aspect = MAJOR_RADIUS / MINOR_RADIUS;
        let m = ((triangles as f64 / (2.0 * aspect)).sqrt().round() as u32).max(3);
        let major = ((m as f64 * aspect).round() as u32).max(3);
        Self { major_segments: major, minor_segments: m, ..Self::default() }
    }

    /// Triangles [`DenseTorus::mesh`] makes: 2·M·m.
    pub fn triangle_count(&self) -> usize {
        2 * self.major_segments as usize * self.minor_segments as usize
    }

    fn noise(&self) -> Noise {
        Noise { octaves: self.octaves, seed: self.seed, ..Noise::new(3, PERIOD, Interp::Quintic) }
    }

    /// The displaced point at (u, v), with the noise given (made once per mesh, not per call).
    fn point(&self, noise: &Noise, u: f64, v: f64) -> [f64; 3] {
        let (st, ct) = (std::f64::consts::TAU * u).sin_cos();
        let (sp, cp) = (std::f64::consts::TAU * v).sin_cos();
        let ring = MAJOR_RADIUS + MINOR_RADIUS * cp;
        let base = [ring * ct, MINOR_RADIUS * sp, ring * st];
        let n = [cp * ct, sp, cp * st];
        let h = self.amplitude * (noise.fractal(base.map(|x| x * FREQUENCY + OFFSET)) - 0.5);
        [0, 1, 2].map(|k| base[k] + h * n[k])
    }

    /// The unit outward normal from central differences of P, with the noise given.
    fn normal_with(&self, noise: &Noise, u: f64, v: f64) -> [f64; 3] {
        let d = |a: [f64; 3], b: [f64; 3]| [0, 1, 2].map(|k| (a[k] - b[k]) / (2.0 * STEP));
        let du = d(self.point(noise, u + STEP, v), self.point(noise, u - STEP, v));
        let dv = d(self.point(noise, u, v + STEP), self.point(noise, u, v - STEP));
        // ∂P/∂v × ∂P/∂u points outwards (at u = v = 0 the base normal is +X).
        let c = [dv[1] * du[2] - dv[2] * du[1], dv[2] * du[0] - dv[0] * du[2], dv[0] * du[1] - dv[1] * du[0]];
        let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        c.map(|x| x / len)
    }

    /// The displaced surface point at (u, v) (both periodic with period 1).
    pub fn position(&self, u: f64, v: f64) -> [f64; 3] {
        self.point(&self.noise(), u, v)
    }

    /// The unit outward normal of the displaced surface at (u, v): ∂P/∂v × ∂P/∂u by central
    /// differences of step 1e-6 in f64, so exact to about 1e-10 (the quintic noise is C²).
    pub fn normal(&self, u: f64, v: f64) -> [f64; 3] {
        self.normal_with(&self.noise(), u, v)
    }

    /// The displaced mesh: (M + 1) × (m + 1) vertices (the seam row and column duplicated, so
    /// u = 0 and u = 1 are distinct vertices with equal positions), u = i/M, v = j/m, the exact
    /// normals of [`DenseTorus::normal`], 2·M·m counter-clockwise triangles facing outwards,
    /// and one grey material. Rows are generated in parallel.
    pub fn mesh(&self) -> Mesh {
        let (nu, nv) = (self.major_segments as usize, self.minor_segments as usize);
        let noise = self.noise();
        let row = nv + 1;
        let vertex_count = (nu + 1) * row;
        let mut positions = vec![[0.0f32; 3]; vertex_count];
        let mut normals = vec![[0.0f32; 3]; vertex_count];
        let mut texcoords = vec![[0.0f32; 2]; vertex_count];
        positions
            .par_chunks_mut(row)
            .zip(normals.par_chunks_mut(row))
            .zip(texcoords.par_chunks_mut(row))
            .enumerate()
            .for_each(|(i, ((p, n), t))| {
                // The seam's ends are exact: 1.0 is i/M with i = M, and its point is the same
                // as at 0 up to sin/cos rounding; use u = 0's values so they coincide bitwise.
                let u = if i == nu { 0.0 } else { i as f64 / nu as f64 };
                for j in 0..row {
                    let v = if j == nv { 0.0 } else { j as f64 / nv as f64 };
                    p[j] = self.point(&noise, u, v).map(|x| x as f32);
                    n[j] = self.normal_with(&noise, u, v).map(|x| x as f32);
                    t[j] = [i as f32 / nu as f32, j as f32 / nv as f32];
                }
            });
        let mut indices = vec![0u32; 6 * nu * nv];
        indices.par_chunks_mut(6 * nv).enumerate().for_each(|(i, cells)| {
            for (j, c) in cells.chunks_exact_mut(6).enumerate() {
                let a = (i * row + j) as u32;
                let (av, au, auv) = (a + 1, a + row as u32, a + row as u32 + 1);
                // (a, a+v, a+u) and (a+u, a+v, a+u+v): (b − a) × (c − a) ∝ ∂v × ∂u, outwards.
                c.copy_from_slice(&[a, av, au, au, av, auv]);
            }
        });
        Mesh::one_material(positions, normals, texcoords, indices, "dense_torus", Material::grey())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ashlar::model::DrawRange;
    use glam::Vec3;

    fn small() -> DenseTorus {
        DenseTorus { major_segments: 40, minor_segments: 14, ..DenseTorus::default() }
    }

    #[test]
    fn triangle_count_and_sizes() {
        let t = small();
        let mesh = t.mesh();
        assert_eq!(mesh.triangle_count(), 2 * 40 * 14);
        assert_eq!(mesh.triangle_count(), t.triangle_count());
        assert_eq!(mesh.positions.len(), 41 * 15);
        assert_eq!(mesh.ranges, vec![DrawRange { first: 0, count: mesh.indices.len() as u32, material: 0 }]);
        assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
        let big = DenseTorus::with_triangles(4_000_000);
        let n = big.triangle_count() as f64;
        assert!((n / 4e6 - 1.0).abs() < 0.01, "{n}");
        assert!((big.major_segments as f64 / big.minor_segments as f64 - MAJOR_RADIUS / MINOR_RADIUS).abs() < 0.01);
    }

    #[test]
    fn texcoords_cover_the_unit_square() {
        let mesh = small().mesh();
        let uv = mesh.texcoords.as_ref().unwrap();
        assert!(uv.iter().flatten().all(|&x| (0.0..=1.0).contains(&x)));
        for k in 0..2 {
            assert_eq!(uv.iter().map(|t| t[k]).fold(f32::INFINITY, f32::min), 0.0);
            assert_eq!(uv.iter().map(|t| t[k]).fold(f32::NEG_INFINITY, f32::max), 1.0);
        }
    }

    #[test]
    fn seam_vertices_coincide() {
        let t = small();
        let mesh = t.mesh();
        let (nu, nv) = (40usize, 14usize);
        let at = |i: usize, j: usize| i * (nv + 1) + j;
        for j in 0..=nv {
            assert_eq!(mesh.positions[at(0, j)], mesh.positions[at(nu, j)], "u seam at j = {j}");
            assert_eq!(mesh.normals[at(0, j)], mesh.normals[at(nu, j)]);
        }
        for i in 0..=nu {
            assert_eq!(mesh.positions[at(i, 0)], mesh.positions[at(i, nv)], "v seam at i = {i}");
        }
        // Periodic in u and v: the surface itself has no seam.
        let (a, b) = (t.position(0.3, 1.0), t.position(0.3, 0.0));
        assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-12));
    }

    #[test]
    fn normals_are_unit_and_agree_with_the_triangles() {
        let t = small();
        let mesh = t.mesh();
        assert!(mesh.normals.iter().all(|n| (Vec3::from(*n).length() - 1.0).abs() < 1e-5));
        let mut max_angle = 0.0f32;
        for tri in mesh.indices.chunks_exact(3) {
            let p = [0, 1, 2].map(|k| Vec3::from(mesh.positions[tri[k] as usize]));
            let g = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            // Outwards: away from the tube's centre line, the circle of radius R in XZ.
            let c = p[0] - Vec3::new(p[0].x, 0.0, p[0].z).normalize() * MAJOR_RADIUS as f32;
            assert!(g.dot(c) > 0.0, "triangle {tri:?} faces inwards");
            for &i in tri {
                let n = Vec3::from(mesh.normals[i as usize]);
                max_angle = max_angle.max(g.dot(n).clamp(-1.0, 1.0).acos());
            }
        }
        // Facets of a 40 × 14 torus differ from the smooth normal by up to about 2π/14 ≈ 26°
        // plus the bumps' slope; reversed winding would give ~180°.
        assert!(max_angle.to_degrees() < 60.0, "{}", max_angle.to_degrees());
        // The displaced normal is not the base normal: the bumps tilt it.
        let base = |u: f64, v: f64| {
            let (st, ct) = (std::f64::consts::TAU * u).sin_cos();
            let (sp, cp) = (std::f64::consts::TAU * v).sin_cos();
            [cp * ct, sp, cp * st]
        };
        let tilt = (0..200)
            .map(|k| {
                let (u, v) = (k as f64 / 200.0, (k * 7 % 200) as f64 / 200.0);
                let (n, b) = (t.normal(u, v), base(u, v));
                (n[0] * b[0] + n[1] * b[1] + n[2] * b[2]).clamp(-1.0, 1.0).acos().to_degrees()
            })
            .fold(0.0, f64::max);
        assert!(tilt > 2.0 && tilt < 60.0, "largest tilt from the base normal {tilt}°");
    }

    #[test]
    fn normal_matches_the_mesh_normal_at_its_vertices() {
        let t = small();
        let mesh = t.mesh();
        let n = t.normal(3.0 / 40.0, 5.0 / 14.0);
        let m = mesh.normals[3 * 15 + 5];
        assert!((0..3).all(|k| (n[k] as f32 - m[k]).abs() < 1e-6));
    }
}
