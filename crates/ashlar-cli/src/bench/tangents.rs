//! `ashlar bench tangents`: the seed's tangent formula against MikkTSpace on one generated
//! grid (2M triangles by default), in the same run, as a ratio.
//!
//! The grid is made in memory (no OBJ parsing in the figures), welded (one vertex per grid
//! point, as an indexed file would give), over a wavy height field so that the tangents vary
//! from vertex to vertex, with analytic unit normals and UVs 0..1. Both methods get the same
//! arrays; MikkTSpace's time includes re-splitting the vertices where corners disagree,
//! because its callers must have that too. A third row times `bevy_mikktspace` alone, writing
//! per-corner tangents into a flat array, to show how much of that is the library.

use std::hint::black_box;
use std::time::{Duration, Instant};

use super::{median, ms, ratio};
use ashlar::model::tangents::{mikktspace, seed_tangents};
use crate::{Error, Result};

/// Options of `ashlar bench tangents`.
#[derive(clap::Args, Debug, Clone)]
pub struct TangentsBenchArgs {
    /// Quads per side of the generated grid (1000: 2M triangles)
    #[arg(long, default_value_t = 1000)]
    pub grid: u32,
    /// Runs per method (the median is reported)
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
}

/// A welded `grid`×`grid` quad grid in XZ over 0..1, two triangles a quad, wound to face +Y.
struct Grid {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

/// The grid as `bevy_mikktspace` reads it, with a flat per-corner output: the library's own
/// cost, without ashlar's normalising, fallbacks and re-split.
struct Bare<'a> {
    grid: &'a Grid,
    out: Vec<[f32; 4]>,
}

impl bevy_mikktspace::Geometry for Bare<'_> {
    fn num_faces(&self) -> usize {
        self.grid.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.grid.positions[self.grid.indices[face * 3 + vert] as usize]
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.grid.normals[self.grid.indices[face * 3 + vert] as usize]
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.grid.uvs[self.grid.indices[face * 3 + vert] as usize]
    }
    fn set_tangent(&mut self, tangent: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        if let Some(t) = tangent {
            self.out[face * 3 + vert] = t.tangent_encoded();
        }
    }
}

/// The grid over h(x, z) = 0.05·sin(9x)·cos(7z) (the height field `bench obj` uses), with
/// normals from the analytic gradient.
fn grid(grid: u32) -> Grid {
    let n = grid + 1;
    let count = n as usize * n as usize;
    let mut g = Grid {
        positions: Vec::with_capacity(count),
        normals: Vec::with_capacity(count),
        uvs: Vec::with_capacity(count),
        indices: Vec::with_capacity(6 * grid as usize * grid as usize),
    };
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 / grid as f32, j as f32 / grid as f32);
            let h = 0.05 * (9.0 * x).sin() * (7.0 * z).cos();
            let (dx, dz) = (0.45 * (9.0 * x).cos() * (7.0 * z).cos(), -0.35 * (9.0 * x).sin() * (7.0 * z).sin());
            let len = (dx * dx + 1.0 + dz * dz).sqrt();
            g.positions.push([x, h, z]);
            g.normals.push([-dx / len, 1.0 / len, -dz / len]);
            // v runs against z, so (u, v) is right-handed about +Y, as a textured floor is.
            g.uvs.push([x, 1.0 - z]);
        }
    }
    for j in 0..grid {
        for i in 0..grid {
            let a = j * n + i;
            let (b, c, d) = (a + 1, a + n + 1, a + n);
            // Counter-clockwise seen from +Y: a (x, z) → d (x, z+1) → c → b.
            g.indices.extend_from_slice(&[a, d, c, a, c, b]);
        }
    }
    g
}

/// Runs the benchmark and prints its figures.
pub fn run(args: &TangentsBenchArgs) -> Result<()> {
    let runs = args.runs.max(1);
    let side = args.grid.max(1);
    if (side as u64 + 1).pow(2) > u32::MAX as u64 {
        return Err(Error::Usage(format!("--grid {side} has more vertices than u32 indices can number")));
    }
    let t = Instant::now();
    let g = grid(side);
    let made = t.elapsed();
    let triangles = g.indices.len() / 3;
    println!(
        "ashlar bench tangents: {side}x{side}-quad wavy grid ({triangles} triangles, {} vertices, made in {:.0} ms), {runs} runs each (medians)",
        g.positions.len(),
        ms(made)
    );

    // Interleaved, so a slow spell of this shared machine falls on both alike.
    let (mut seed_t, mut mikk_t, mut bare_t) = (Vec::new(), Vec::new(), Vec::new());
    let (mut seed_out, mut mikk_out) = (None, None);
    for _ in 0..runs {
        let t = Instant::now();
        let s = black_box(seed_tangents(black_box(&g.positions), &g.normals, &g.uvs, &g.indices));
        seed_t.push(t.elapsed());
        // Dropped outside the timing: freeing is not the method's work.
        seed_out = Some(s);

        let t = Instant::now();
        let m = black_box(mikktspace(black_box(&g.positions), &g.normals, &g.uvs, &g.indices).map_err(Error::Usage)?);
        mikk_t.push(t.elapsed());
        mikk_out = Some(m);

        let mut bare = Bare { grid: &g, out: vec![[0.0; 4]; g.indices.len()] };
        let t = Instant::now();
        bevy_mikktspace::generate_tangents(black_box(&mut bare)).map_err(|e| Error::Usage(format!("bevy_mikktspace: {e}")))?;
        bare_t.push(t.elapsed());
        black_box(&bare.out);
    }
    let (seed_out, mikk_out) = (seed_out.expect("runs ≥ 1"), mikk_out.expect("runs ≥ 1"));
    let (seed, mikk, bare): (Duration, Duration, Duration) = (median(seed_t), median(mikk_t), median(bare_t));
    let rate = |d: Duration| triangles as f64 / d.as_secs_f64().max(1e-9) / 1e6;

    println!("\n   {:<52} {:>9} {:>7} {:>13} {:>10}", "", "time", "ratio", "Mtriangles/s", "vertices");
    println!(
        "   {:<52} {:>6.0} ms {:>6.2}x {:>13.2} {:>10}",
        "baseline: seed_tangents (per-vertex mean of T, B)",
        ms(seed),
        1.0,
        rate(seed),
        seed_out.tangents.len()
    );
    println!(
        "   {:<52} {:>6.0} ms {:>6.2}x {:>13.2} {:>10}",
        "mikktspace (bevy_mikktspace + re-split)",
        ms(mikk),
        ratio(mikk, seed),
        rate(mikk),
        mikk_out.positions.len()
    );
    println!(
        "   {:<52} {:>6.0} ms {:>6.2}x {:>13.2} {:>10}",
        "  of which bevy_mikktspace::generate_tangents alone",
        ms(bare),
        ratio(bare, seed),
        rate(bare),
        "-"
    );
    println!(
        "\n   MikkTSpace / seed: {:.2}x. MikkTSpace re-split {} input vertices into {} (+{}); \
         fallbacks: seed {} vertices, MikkTSpace {} corners",
        ratio(mikk, seed),
        g.positions.len(),
        mikk_out.positions.len(),
        mikk_out.positions.len().saturating_sub(g.positions.len()),
        seed_out.fallback_vertices,
        mikk_out.fallback_corners
    );
    Ok(())
}
