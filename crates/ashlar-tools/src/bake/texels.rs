//! LOW's UV layout in texels: which triangle, at which barycentrics, lies under each sample
//! of each texel, and which texels two triangles claim (overlapping islands).
//!
//! Texel (x, y) spans u ∈ [x, x+1]/size and v ∈ [1 − (y+1)/size, 1 − y/size]: row 0 is the
//! top of the image at v = 1, as image files are stored and as the renderer flips them.
//! Samples sit at the texel's centre (one) or at the R2 low-discrepancy points (several),
//! which cover the texel evenly for any count, unlike a square grid.

use glam::DVec2;

use ashlar::model::tangent_frame::TangentFrames;

/// A sample inside a triangle this far (relative barycentric) over an edge still belongs to
/// it: edges shared by two triangles then leave no sample unclaimed.
const INSIDE: f64 = 1e-9;

/// Overlap needs a sample deep inside two triangles; one merely on a shared edge (or within
/// rounding of it) is not an overlap.
const DEEP: f64 = 1e-6;

/// A sample's triangle and barycentrics.
#[derive(Clone, Copy, Debug)]
pub struct Covered {
    /// LOW's triangle.
    pub tri: u32,
    /// Barycentrics on it.
    pub w: [f64; 3],
}

/// The layout: triangles binned by the texel rows they touch.
pub struct Layout<'a> {
    frames: &'a TangentFrames,
    /// The image's side in texels.
    pub size: u32,
    /// Sample offsets inside a texel, in texels.
    pub offsets: Vec<DVec2>,
    bins: Vec<Vec<u32>>,
    /// Triangles with no area in UV (they cover no texel).
    pub degenerate: usize,
}

/// The R2 sequence's offsets (Roberts 2018), centred so one sample is the texel's centre.
fn offsets(samples: u32) -> Vec<DVec2> {
    let g = 1.324_717_957_244_746_f64;
    let (a1, a2) = (1.0 / g, 1.0 / (g * g));
    (0..samples).map(|i| DVec2::new((0.5 + a1 * i as f64).fract(), (0.5 + a2 * i as f64).fract())).collect()
}

impl<'a> Layout<'a> {
    /// Bins `frames`' triangles (whose UVs are LOW's) for a `size`² image with `samples`
    /// samples per texel.
    pub fn new(frames: &'a TangentFrames, size: u32, samples: u32) -> Self {
        let mut bins = vec![Vec::new(); size as usize];
        let mut degenerate = 0;
        for tri in 0..frames.triangles() {
            let p = Self::texel_space(frames, tri, size);
            if (p[1] - p[0]).perp_dot(p[2] - p[0]).abs() < 1e-12 {
                degenerate += 1;
                continue;
            }
            let (lo, hi) = (p[0].y.min(p[1].y).min(p[2].y), p[0].y.max(p[1].y).max(p[2].y));
            if !(lo.is_finite() && hi.is_finite()) {
                degenerate += 1;
                continue;
            }
            let y0 = lo.floor().max(0.0) as usize;
            let y1 = (hi.floor().max(0.0) as usize).min(size as usize - 1);
            for bin in bins.iter_mut().take(y1 + 1).skip(y0) {
                bin.push(tri as u32);
            }
        }
        Self { frames, size, offsets: offsets(samples), bins, degenerate }
    }

    fn texel_space(frames: &TangentFrames, tri: usize, size: u32) -> [DVec2; 3] {
        let n = size as f64;
        frames.uv_corners(tri).map(|uv| DVec2::new(uv.x * n, (1.0 - uv.y) * n))
    }

    /// Row `y`'s samples, texel-major (`size` × samples), and how many of its texels two
    /// triangles claim.
    pub fn row(&self, y: u32) -> (Vec<Option<Covered>>, usize) {
        let (n, s) = (self.size as usize, self.offsets.len());
        let mut out: Vec<Option<Covered>> = vec![None; n * s];
        let mut overlapped = vec![false; n];
        for &tri in &self.bins[y as usize] {
            let p = Self::texel_space(self.frames, tri as usize, self.size);
            let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
            let (lo, hi) = (p[0].x.min(p[1].x).min(p[2].x), p[0].x.max(p[1].x).max(p[2].x));
            let x0 = lo.floor().max(0.0) as usize;
            let x1 = (hi.floor().max(0.0) as usize).min(n - 1);
            for x in x0..=x1 {
                for (k, o) in self.offsets.iter().enumerate() {
                    let q = DVec2::new(x as f64, y as f64) + *o;
                    let w1 = (q - p[0]).perp_dot(p[2] - p[0]) / area;
                    let w2 = (p[1] - p[0]).perp_dot(q - p[0]) / area;
                    let w = [1.0 - w1 - w2, w1, w2];
                    let inside = w.iter().copied().fold(f64::INFINITY, f64::min);
                    if inside < -INSIDE {
                        continue;
                    }
                    let slot = &mut out[x * s + k];
                    match slot {
                        None => *slot = Some(Covered { tri, w }),
                        Some(c) => {
                            let theirs = c.w.iter().copied().fold(f64::INFINITY, f64::min);
                            if inside > DEEP && theirs > DEEP {
                                overlapped[x] = true;
                            }
                        }
                    }
                }
            }
        }
        (out, overlapped.iter().filter(|&&o| o).count())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r2_offsets_stay_inside_the_texel_and_start_at_its_centre() {
        let o = offsets(16);
        assert_eq!(o[0], DVec2::splat(0.5));
        assert!(o.iter().all(|p| (0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y)));
        // Evenly spread: every quadrant of the texel holds some of 16 samples.
        for (qx, qy) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert!(o.iter().any(|p| (p.x >= 0.5) as i32 == qx && (p.y >= 0.5) as i32 == qy));
        }
    }
}
