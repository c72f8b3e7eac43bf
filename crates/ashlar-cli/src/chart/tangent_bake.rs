//! The `tangents` chart's CPU side: a tangent-space normal map baked against one mesh's
//! MikkTSpace frame, and the angle between the normal a shader would shade with and the
//! exact perturbed normal, by the shader's own arithmetic (`shaders/normal_map.glsl`).
//!
//! The bake is what a baker does for a low-poly mesh: each texel's centre (u, v) is found on
//! the triangle that covers it in UV, the mesh's MikkTSpace tangent, sign and normal are
//! interpolated there as the rasteriser would (unnormalised), B = w·(N × T), and the exact
//! n'(u, v) is written as the t that solves t.x·T + t.y·B + t.z·N ∥ n', i.e. in that very
//! frame. MikkTSpace read back is then exact at texel centres, and the seed's frames read the
//! same texels against frames of their own: the difference is what the chart measures.

use glam::{DVec2, DVec3};

use super::tangent_surfaces::Shape;
use ashlar::model::tangent_frame::{mikk_frame, seed_frame, to_tangent};
use ashlar::model::MikkMesh;

/// A tangent-space normal map: unit t per texel, row y at v = (y + ½)/size, column x at
/// u = (x + ½)/size (uploaded without a flip, so the sampler's t is v).
pub struct NormalTexture {
    pub size: u32,
    pub texels: Vec<DVec3>,
}

impl NormalTexture {
    /// Bilinear at (u, v), repeat-wrapped on both axes like the renderer's normal-map sampler
    /// (`SamplerDesc::default()`), decoded: the encoding (t + 1)/2 is linear, so filtering
    /// the decoded values is filtering the stored ones.
    pub fn bilinear(&self, u: f64, v: f64) -> DVec3 {
        let n = self.size as i64;
        let (x, y) = (u * n as f64 - 0.5, v * n as f64 - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |dx: i64, dy: i64| {
            let (c, r) = ((x0 as i64 + dx).rem_euclid(n), (y0 as i64 + dy).rem_euclid(n));
            self.texels[(r * n + c) as usize]
        };
        at(0, 0) * ((1.0 - fx) * (1.0 - fy)) + at(1, 0) * (fx * (1.0 - fy)) + at(0, 1) * ((1.0 - fx) * fy) + at(1, 1) * (fx * fy)
    }

    /// The texels as uploaded: RGBA32F, (t + 1)/2, alpha 1.
    pub fn rgba32f(&self) -> Vec<f32> {
        self.texels.iter().flat_map(|t| [(t.x * 0.5 + 0.5) as f32, (t.y * 0.5 + 0.5) as f32, (t.z * 0.5 + 0.5) as f32, 1.0]).collect()
    }

    /// The same map stored in 8 bits a channel (as an RGBA8 file would hold it), decoded.
    pub fn rgba8(&self) -> Self {
        let q = |c: f64| ((c * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() / 255.0 * 2.0 - 1.0;
        Self { size: self.size, texels: self.texels.iter().map(|t| DVec3::new(q(t.x), q(t.y), q(t.z))).collect() }
    }
}

fn d3(a: [f32; 3]) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

fn d2(a: [f32; 2]) -> DVec2 {
    DVec2::new(a[0] as f64, a[1] as f64)
}

/// Bakes `shape`'s exact perturbed normals, `size`² texels, against `mesh`'s MikkTSpace frame
/// (see the module note). Texels no triangle covers, or where the frame is singular, hold
/// the flat (0, 0, 1).
pub fn bake(shape: Shape, mesh: &MikkMesh, size: u32) -> NormalTexture {
    let n = size as usize;
    let mut texels = vec![DVec3::Z; n * n];
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).max(1);
    let per = n.div_ceil(threads).max(1);
    std::thread::scope(|s| {
        for (band, rows) in texels.chunks_mut(per * n).enumerate() {
            s.spawn(move || {
                let (r0, r1) = (band * per, band * per + rows.len() / n);
                let mut done = vec![false; rows.len()];
                for tri in mesh.indices.chunks_exact(3) {
                    let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
                    let uv = [a, b, c].map(|i| d2(mesh.uvs[i]) * n as f64);
                    let area = (uv[1] - uv[0]).perp_dot(uv[2] - uv[0]);
                    if area.abs() < 1e-12 {
                        continue;
                    }
                    let lo = uv[0].min(uv[1]).min(uv[2]);
                    let hi = uv[0].max(uv[1]).max(uv[2]);
                    let (x0, x1) = ((lo.x - 0.5).floor().max(0.0) as usize, ((hi.x - 0.5).ceil().max(0.0) as usize).min(n - 1));
                    let (y0, y1) = (((lo.y - 0.5).floor().max(0.0) as usize).max(r0), ((hi.y - 0.5).ceil().max(0.0) as usize).min(r1.saturating_sub(1)));
                    for y in y0..=y1 {
                        for x in x0..=x1 {
                            let at = (y - r0) * n + x;
                            if y >= r1 || done[at] {
                                continue;
                            }
                            let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                            // Barycentrics, with a sliver of slack so edges shared by two
                            // triangles are covered by one or the other.
                            let w1 = (p - uv[0]).perp_dot(uv[2] - uv[0]) / area;
                            let w2 = (uv[1] - uv[0]).perp_dot(p - uv[0]) / area;
                            let w0 = 1.0 - w1 - w2;
                            if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                                continue;
                            }
                            let w = [w0, w1, w2];
                            let frame = mikk_frame([a, b, c].map(|i| mesh.tangents[i]), [a, b, c].map(|i| mesh.normals[i]), w);
                            let (u, v) = (p.x / n as f64, p.y / n as f64);
                            rows[at] = to_tangent(frame, shape.perturbed(u, v));
                            done[at] = true;
                        }
                    }
                }
            });
        }
    });
    NormalTexture { size, texels }
}

/// One method's vertex streams, as the renderer uploads them.
pub enum Frames<'a> {
    /// The seed's (or seed + Gram–Schmidt) T and B on the mesh's own vertices.
    Seed { positions: &'a [[f32; 3]], normals: &'a [[f32; 3]], uvs: &'a [[f32; 2]], indices: &'a [u32], t: &'a [[f32; 3]], b: &'a [[f32; 3]] },
    /// MikkTSpace's split mesh.
    Mikk(&'a MikkMesh),
}

/// The shaded normal at barycentrics `w` of triangle `tri`, and the (u, v) there: the
/// fragment shader's arithmetic on the interpolants (normal_map.glsl, strength 1, +y green).
fn shade(frames: &Frames, tri: usize, w: [f64; 3], map: &NormalTexture) -> (DVec3, DVec2) {
    let (indices, normals, uvs) = match frames {
        Frames::Seed { indices, normals, uvs, .. } => (*indices, *normals, *uvs),
        Frames::Mikk(m) => (&m.indices[..], &m.normals[..], &m.uvs[..]),
    };
    let ix = [0, 1, 2].map(|k| indices[tri * 3 + k] as usize);
    let uv = d2(uvs[ix[0]]) * w[0] + d2(uvs[ix[1]]) * w[1] + d2(uvs[ix[2]]) * w[2];
    let t = map.bilinear(uv.x, uv.y).normalize_or(DVec3::Z);
    // The shader's own frames (`model::tangent_frame`, NORMAL_MAP 1 and 2).
    let frame = match frames {
        Frames::Seed { t: tan, b: bit, .. } => seed_frame(ix.map(|i| tan[i]), ix.map(|i| bit[i]), ix.map(|i| normals[i]), w),
        Frames::Mikk(m) => mikk_frame(ix.map(|i| m.tangents[i]), ix.map(|i| m.normals[i]), w),
    };
    ((frame * t).normalize_or_zero(), uv)
}

/// Area-weighted statistics of the angle between shaded and exact normals, in degrees.
#[derive(Clone, Copy, Debug)]
pub struct AngleError {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
    pub samples: usize,
}

/// The angle between the shaded normal and `shape`'s exact n' at the same (u, v), over about
/// `target` points: each triangle is cut into k² equal sub-triangles (k the same for all)
/// and sampled at their centroids, weighted by the triangle's area over k². Triangles with
/// no area (the sphere's pole caps) weigh nothing.
pub fn angle_error(shape: Shape, frames: &Frames, map: &NormalTexture, target: usize) -> AngleError {
    let (positions, indices) = match frames {
        Frames::Seed { positions, indices, .. } => (*positions, *indices),
        Frames::Mikk(m) => (&m.positions[..], &m.indices[..]),
    };
    let tris = indices.len() / 3;
    let k = ((target as f64 / tris.max(1) as f64).sqrt().ceil() as usize).max(1);
    let kf = k as f64;
    let mut points = Vec::with_capacity(k * k);
    for i in 0..k {
        for j in 0..k - i {
            points.push([(3 * i + 1) as f64 / (3.0 * kf), (3 * j + 1) as f64 / (3.0 * kf)]);
            if i + j + 1 < k {
                points.push([(3 * i + 2) as f64 / (3.0 * kf), (3 * j + 2) as f64 / (3.0 * kf)]);
            }
        }
    }
    let mut samples: Vec<(f64, f64)> = Vec::with_capacity(tris * points.len());
    for tri in 0..tris {
        let p = [0, 1, 2].map(|k| d3(positions[indices[tri * 3 + k] as usize]));
        let weight = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length() / points.len() as f64;
        if weight <= 0.0 {
            continue;
        }
        for &[a, b] in &points {
            let (n, uv) = shade(frames, tri, [1.0 - a - b, a, b], map);
            let want = shape.perturbed(uv.x, uv.y);
            samples.push((n.dot(want).clamp(-1.0, 1.0).acos().to_degrees(), weight));
        }
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = samples.iter().map(|s| s.1).sum();
    let mean = samples.iter().map(|s| s.0 * s.1).sum::<f64>() / total.max(f64::MIN_POSITIVE);
    let (mut acc, mut p95) = (0.0, 0.0);
    for s in &samples {
        acc += s.1;
        p95 = s.0;
        if acc >= 0.95 * total {
            break;
        }
    }
    AngleError { mean, p95, max: samples.last().map_or(0.0, |s| s.0), samples: samples.len() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ashlar::model::mikktspace;

    /// Read back against the frame it was baked in, the map gives n' at every texel centre;
    /// between them only bilinear filtering errs, so the mean error is a small fraction of
    /// a degree even on a coarse mesh.
    #[test]
    fn mikktspace_reads_its_own_bake_back() {
        for shape in Shape::ALL {
            let m = shape.mesh(6);
            let mk = mikktspace(&m.positions, &m.normals, m.texcoords.as_ref().unwrap(), &m.indices).unwrap();
            let map = bake(shape, &mk, 256);
            let e = angle_error(shape, &Frames::Mikk(&mk), &map, 20_000);
            assert!(e.mean < 0.2 && e.samples >= 20_000, "{shape:?}: {e:?}");
        }
    }
}
