//! The cube map's geometry on the CPU: the Vulkan spec's face selection (direction → face and
//! (s, t), and back), the equirectangular convention, horizontal and vertical crosses, and the
//! reference conversion from an equirectangular image to six faces that the GPU conversion
//! and the tests are measured against.
//!
//! Conventions (world space, right-handed, +Y up as in OBJ):
//! - layers 0..5 are +X, −X, +Y, −Y, +Z, −Z; each face is stored top row first (t = 0);
//! - equirectangular: u = 0.5 + atan2(d.x, −d.z) / 2π, v (from the top) = 0.5 − asin(d.y) / π,
//!   so the centre column looks along −Z, +X is at u = 0.75 and the top row is +Y;
//! - horizontal cross (4×3 faces): +Y at row 0 column 1; −X, +Z, +X, −Z in row 1; −Y at row 2
//!   column 1. Vertical cross (3×4): the same three rows in columns 0–2, and −Z rotated by 180°
//!   at row 3 column 1.
//!
//! Hand-written: the spec's face table and these layouts are a few lines each, and no crate
//! implements them with these conventions.

use glam::DVec3;

/// A cube face, in layer order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Face {
    /// Layer 0.
    PosX,
    /// Layer 1.
    NegX,
    /// Layer 2.
    PosY,
    /// Layer 3.
    NegY,
    /// Layer 4.
    PosZ,
    /// Layer 5.
    NegZ,
}

/// Every face, in layer order.
pub const FACES: [Face; 6] = [Face::PosX, Face::NegX, Face::PosY, Face::NegY, Face::PosZ, Face::NegZ];

impl Face {
    /// The array layer.
    pub fn layer(self) -> usize {
        self as usize
    }

    /// The conventional file-name stem: px, nx, py, ny, pz, nz.
    pub fn stem(self) -> &'static str {
        ["px", "nx", "py", "ny", "pz", "nz"][self as usize]
    }

    /// (sc, tc, ma) of the spec's table for a direction whose major axis is this face's.
    fn axes(self, d: DVec3) -> (f64, f64, f64) {
        match self {
            Face::PosX => (-d.z, -d.y, d.x),
            Face::NegX => (d.z, -d.y, d.x),
            Face::PosY => (d.x, d.z, d.y),
            Face::NegY => (d.x, -d.z, d.y),
            Face::PosZ => (d.x, -d.y, d.z),
            Face::NegZ => (-d.x, -d.y, d.z),
        }
    }
}

/// The face a direction selects and its (s, t) in [0, 1], per "Cube Map Face Selection" in
/// the Vulkan spec. Ties between faces (edges, corners) go to X, then Y, then Z; the spec only
/// says they *should* be consistent, so tests judge sampled colours, not the face.
pub fn face_of(d: DVec3) -> (Face, f64, f64) {
    let a = d.abs();
    let face = if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 { Face::PosX } else { Face::NegX }
    } else if a.y >= a.z {
        if d.y >= 0.0 { Face::PosY } else { Face::NegY }
    } else if d.z >= 0.0 {
        Face::PosZ
    } else {
        Face::NegZ
    };
    let (sc, tc, ma) = face.axes(d);
    (face, 0.5 * sc / ma.abs() + 0.5, 0.5 * tc / ma.abs() + 0.5)
}

/// The (unnormalised) direction through (s, t) of `face`: the inverse of [`face_of`].
pub fn direction(face: Face, s: f64, t: f64) -> DVec3 {
    let (sc, tc) = (2.0 * s - 1.0, 2.0 * t - 1.0);
    match face {
        Face::PosX => DVec3::new(1.0, -tc, -sc),
        Face::NegX => DVec3::new(-1.0, -tc, sc),
        Face::PosY => DVec3::new(sc, 1.0, tc),
        Face::NegY => DVec3::new(sc, -1.0, -tc),
        Face::PosZ => DVec3::new(sc, -tc, 1.0),
        Face::NegZ => DVec3::new(-sc, -tc, -1.0),
    }
}

/// The equirectangular (u, v) of a direction, v from the top.
pub fn equirect_uv(d: DVec3) -> (f64, f64) {
    let d = d.normalize();
    let u = 0.5 + d.x.atan2(-d.z) / std::f64::consts::TAU;
    let v = 0.5 - d.y.clamp(-1.0, 1.0).asin() / std::f64::consts::PI;
    (u, v)
}

/// The direction at equirectangular (u, v): the inverse of [`equirect_uv`].
pub fn equirect_direction(u: f64, v: f64) -> DVec3 {
    let lon = (u - 0.5) * std::f64::consts::TAU;
    let lat = (0.5 - v) * std::f64::consts::PI;
    DVec3::new(lat.cos() * lon.sin(), lat.sin(), -lat.cos() * lon.cos())
}

/// Six square faces of linear RGBA f32, top row first, in layer order.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeFaces {
    /// Texels per side.
    pub size: u32,
    /// `size`² RGBA texels per face.
    pub faces: [Vec<f32>; 6],
}

/// An RGBA f32 image, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbaF32 {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Four values a texel.
    pub texels: Vec<f32>,
}

impl RgbaF32 {
    fn at(&self, x: i64, y: i64) -> [f32; 4] {
        let (x, y) = (x.clamp(0, self.width as i64 - 1) as usize, y.clamp(0, self.height as i64 - 1) as usize);
        let i = (y * self.width as usize + x) * 4;
        [self.texels[i], self.texels[i + 1], self.texels[i + 2], self.texels[i + 3]]
    }

    /// Bilinear at (u, v) in [0, 1]², wrapping in u (longitude) and clamping in v.
    fn sample_wrapped(&self, u: f64, v: f64) -> [f64; 4] {
        let (w, h) = (self.width as f64, self.height as f64);
        let x = (u - u.floor()) * w - 0.5;
        let y = (v * h - 0.5).clamp(-0.5, h - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let wrap = |x: i64| x.rem_euclid(self.width as i64);
        let mut out = [0.0; 4];
        for (dx, dy, wgt) in [(0, 0, (1.0 - fx) * (1.0 - fy)), (1, 0, fx * (1.0 - fy)), (0, 1, (1.0 - fx) * fy), (1, 1, fx * fy)] {
            let p = self.at(wrap(x0 + dx), y0 + dy);
            for c in 0..4 {
                out[c] += wgt * p[c] as f64;
            }
        }
        out
    }
}

/// The reference conversion: each cube texel is the average of the equirectangular source
/// over the texel's footprint, with n×n stratified samples where n grows with the ratio of the
/// texel's solid angle to a source texel's at that latitude (Filament's idea), so neither the
/// poles pinch nor small faces alias. Capped at 16×16 samples a texel.
pub fn equirect_to_cube(src: &RgbaF32, size: u32) -> CubeFaces {
    let size = size.max(1);
    let faces = FACES.map(|face| {
        let mut out = vec![0.0f32; (size * size * 4) as usize];
        for y in 0..size {
            for x in 0..size {
                let (s, t) = ((x as f64 + 0.5) / size as f64, (y as f64 + 0.5) / size as f64);
                let d = direction(face, s, t);
                // A cube texel's solid angle is (2/size)² / |d|³ on the unit-distance face; a
                // source texel's is (2π/w)(π/h)cos(latitude).
                let texel = (2.0 / size as f64).powi(2) / d.length().powi(3);
                let lat_cos = (d.normalize().y.asin()).cos().max(1e-6);
                let source = std::f64::consts::TAU / src.width as f64 * std::f64::consts::PI / src.height as f64 * lat_cos;
                let n = (texel / source).sqrt().ceil().clamp(1.0, 16.0) as u32;
                let mut acc = [0.0f64; 4];
                for j in 0..n {
                    for i in 0..n {
                        let ss = (x as f64 + (i as f64 + 0.5) / n as f64) / size as f64;
                        let tt = (y as f64 + (j as f64 + 0.5) / n as f64) / size as f64;
                        let (u, v) = equirect_uv(direction(face, ss, tt));
                        let p = src.sample_wrapped(u, v);
                        for c in 0..4 {
                            acc[c] += p[c];
                        }
                    }
                }
                let at = ((y * size + x) * 4) as usize;
                for c in 0..4 {
                    out[at + c] = (acc[c] / (n * n) as f64) as f32;
                }
            }
        }
        out
    });
    CubeFaces { size, faces }
}

/// The seam metric: the mean colour step between texels across the 12 shared face edges,
/// divided by the mean step between neighbouring texels inside the faces along those same
/// edges (each border texel and its inward neighbour). A cube whose faces meet as the spec
/// orients them gives about 1; a flipped or misplaced face, far more.
///
/// The inside steps are taken at the borders, not over whole faces, because a border texel
/// subtends about half the angle of a centre one: against whole faces a clean cube of smooth
/// content would score about 0.66, and one of fine detail lower still.
/// Steps are measured on x / (1 + x) of each channel (Reinhard's curve), so that in an HDR
/// cube a sun of 10⁴ does not outweigh every other step; for 0..1 values it changes little.
pub fn seam_ratio(cube: &CubeFaces) -> f64 {
    let n = cube.size as i64;
    if n < 2 {
        return 1.0;
    }
    let texel = |face: Face, x: i64, y: i64| {
        let i = ((y * n + x) * 4) as usize;
        [0, 1, 2].map(|c| {
            let v = (cube.faces[face.layer()][i + c] as f64).max(0.0);
            v / (1.0 + v)
        })
    };
    let step = |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let (mut across, mut inside) = (0.0, 0.0);
    for face in FACES {
        for y in 0..n {
            for x in 0..n {
                // Off each edge this texel touches: one texel further along the face's plane,
                // which the spec's face selection puts on the neighbouring face; and one
                // texel the other way, inside this face.
                for (dx, dy) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                    let (ox, oy) = (x + dx, y + dy);
                    if (0..n).contains(&ox) && (0..n).contains(&oy) {
                        continue;
                    }
                    let here = texel(face, x, y);
                    let d = direction(face, (ox as f64 + 0.5) / n as f64, (oy as f64 + 0.5) / n as f64);
                    let (f2, s2, t2) = face_of(d);
                    let (x2, y2) = (((s2 * n as f64) as i64).clamp(0, n - 1), ((t2 * n as f64) as i64).clamp(0, n - 1));
                    across += step(here, texel(f2, x2, y2));
                    inside += step(here, texel(face, x - dx, y - dy));
                }
            }
        }
    }
    if inside == 0.0 {
        return if across == 0.0 { 1.0 } else { f64::INFINITY };
    }
    across / inside
}

/// Where each face sits in a cross, as (column, row, rotated by 180°).
fn cross_layout(vertical: bool) -> [(u32, u32, bool); 6] {
    // Layer order: +X, −X, +Y, −Y, +Z, −Z.
    if vertical {
        [(2, 1, false), (0, 1, false), (1, 0, false), (1, 2, false), (1, 1, false), (1, 3, true)]
    } else {
        [(2, 1, false), (0, 1, false), (1, 0, false), (1, 2, false), (1, 1, false), (3, 1, false)]
    }
}

/// What row `y` (0..3n) of the horizontal cross of `n`² faces shows in each of its four
/// cells, left to right: a face's layer and its row, or nothing (black, transparent). A
/// writer can stream the cross row by row from this rather than build it whole.
pub fn cross_row(n: u32, y: u32) -> [Option<(usize, u32)>; 4] {
    let (row, local) = (y / n.max(1), y % n.max(1));
    let mut cells = [None; 4];
    for (layer, (c, r, _)) in cross_layout(false).into_iter().enumerate() {
        if r == row {
            cells[c as usize] = Some((layer, local));
        }
    }
    cells
}

/// Splits a horizontal (4:3) or vertical (3:4) cross, told by its aspect, into faces.
pub fn cross_to_faces(cross: &RgbaF32) -> Result<CubeFaces, String> {
    let (size, texels) = cross_texels(cross.width, cross.height)?;
    let per_face = size as usize * size as usize;
    let mut faces: [Vec<f32>; 6] = Default::default();
    for (i, at) in texels.enumerate() {
        faces[i / per_face].extend_from_slice(&cross.texels[4 * at..4 * at + 4]);
    }
    Ok(CubeFaces { size, faces })
}

/// For a horizontal (4:3) or vertical (3:4) cross of `w`×`h`, told by its aspect: the face
/// size, and the index in the cross of every face texel, face after face in layer order, each
/// top row first. A caller copies texels in whatever encoding it holds them.
pub fn cross_texels(w: u32, h: u32) -> Result<(u32, impl Iterator<Item = usize>), String> {
    let vertical = match (w * 3 == h * 4, w * 4 == h * 3) {
        (true, _) => false,
        (_, true) => true,
        _ => return Err(format!("a cross is 4:3 (horizontal) or 3:4 (vertical); this image is {w}x{h}")),
    };
    let size = if vertical { w / 3 } else { w / 4 };
    if size == 0 {
        return Err(format!("a {w}x{h} cross has no room for a face"));
    }
    let n = size as usize;
    let at = cross_layout(vertical).into_iter().flat_map(move |(col, row, rotated)| {
        (0..n * n).map(move |i| {
            let (x, y) = (i % n, i / n);
            let (sx, sy) = if rotated { (n - 1 - x, n - 1 - y) } else { (x, y) };
            (row as usize * n + sy) * w as usize + col as usize * n + sx
        })
    });
    Ok((size, at))
}

/// The faces laid out as a horizontal cross; the six unused cells are transparent black.
pub fn faces_to_cross(cube: &CubeFaces) -> RgbaF32 {
    let (width, height, texels) = faces_to_cross_as(cube, |_, v| v);
    RgbaF32 { width, height, texels }
}

/// As [`faces_to_cross`], each value (with its channel, 0..4) converted by `f` as it is
/// placed, so an 8-bit cross never needs the f32 one: (width, height, RGBA values).
pub fn faces_to_cross_as<T: Copy + Default>(cube: &CubeFaces, f: impl Fn(usize, f32) -> T) -> (u32, u32, Vec<T>) {
    cross_from(cube.size, |layer| cube.faces[layer].as_slice(), f)
}

/// As [`faces_to_cross_as`], with face `layer`'s `n`² linear RGBA values asked of `face` one
/// face at a time, so a caller holding faces in another encoding decodes one at a time.
pub fn cross_from<T: Copy + Default, F: AsRef<[f32]>>(n: u32, face: impl Fn(usize) -> F, f: impl Fn(usize, f32) -> T) -> (u32, u32, Vec<T>) {
    let (w, h) = (4 * n, 3 * n);
    let mut texels = vec![T::default(); (w as usize) * (h as usize) * 4];
    for (layer, (col, row, _)) in cross_layout(false).into_iter().enumerate() {
        let face = face(layer);
        let face = face.as_ref();
        for y in 0..n {
            let src = &face[(y * n * 4) as usize..((y + 1) * n * 4) as usize];
            let at = (((row * n + y) * w + col * n) * 4) as usize;
            for (k, (d, &v)) in texels[at..at + src.len()].iter_mut().zip(src).enumerate() {
                *d = f(k % 4, v);
            }
        }
    }
    (w, h, texels)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a.normalize() - b.normalize()).length() < 1e-9
    }

    #[test]
    fn axis_directions_hit_face_centres_in_layer_order() {
        let axes = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z, DVec3::NEG_Z];
        for (d, face) in axes.into_iter().zip(FACES) {
            let (f, s, t) = face_of(d);
            assert_eq!((f, s, t), (face, 0.5, 0.5), "{d:?}");
            assert_eq!(f.layer(), face as usize);
        }
        // The issue's +X row of the table: s = ½(−rz/|rx|) + ½, t = ½(−ry/|rx|) + ½.
        let (f, s, t) = face_of(DVec3::new(2.0, 0.5, -1.0));
        assert_eq!(f, Face::PosX);
        assert!((s - 0.75).abs() < 1e-12 && (t - 0.375).abs() < 1e-12, "{s} {t}");
    }

    #[test]
    fn face_selection_and_direction_are_inverses() {
        let mut x = 12345u64;
        for _ in 0..2000 {
            let mut r = || {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            };
            let d = DVec3::new(r(), r(), r());
            if d.length() < 1e-3 {
                continue;
            }
            let (f, s, t) = face_of(d);
            assert!((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t));
            assert!(close(direction(f, s, t), d), "{d:?} -> {f:?} {s} {t}");
        }
    }

    #[test]
    fn equirect_convention_is_the_documented_one() {
        let (u, v) = equirect_uv(DVec3::NEG_Z);
        assert!((u - 0.5).abs() < 1e-12 && (v - 0.5).abs() < 1e-12, "centre looks along -Z");
        assert!((equirect_uv(DVec3::X).0 - 0.75).abs() < 1e-12, "+X at u = 0.75");
        assert!(equirect_uv(DVec3::Y).1.abs() < 1e-12, "top row is +Y");
        assert!((equirect_uv(DVec3::NEG_Y).1 - 1.0).abs() < 1e-12);
        for (u, v) in [(0.1, 0.3), (0.75, 0.5), (0.33, 0.9)] {
            let (uu, vv) = equirect_uv(equirect_direction(u, v));
            assert!((uu - u).abs() < 1e-9 && (vv - v).abs() < 1e-9);
        }
    }

    #[test]
    fn the_cross_row_by_row_is_the_cross() {
        let n = 3;
        let cube = CubeFaces { size: n, faces: std::array::from_fn(|l| (0..n * n * 4).map(|i| (l * 100) as f32 + i as f32).collect()) };
        let whole = faces_to_cross(&cube);
        for y in 0..3 * n {
            let mut row = Vec::new();
            for cell in cross_row(n, y) {
                match cell {
                    Some((layer, r)) => row.extend_from_slice(&cube.faces[layer][(r * n * 4) as usize..((r + 1) * n * 4) as usize]),
                    None => row.extend(std::iter::repeat_n(0.0, (n * 4) as usize)),
                }
            }
            assert_eq!(row, whole.texels[(y * 4 * n * 4) as usize..((y + 1) * 4 * n * 4) as usize], "row {y}");
        }
    }

    #[test]
    fn crosses_round_trip_and_the_vertical_one_turns_nz() {
        let n = 3u32;
        let faces: [Vec<f32>; 6] = std::array::from_fn(|f| (0..n * n).flat_map(|i| [f as f32, i as f32, 0.0, 1.0]).collect());
        let cube = CubeFaces { size: n, faces };
        let cross = faces_to_cross(&cube);
        assert_eq!((cross.width, cross.height), (12, 9));
        assert_eq!(cross_to_faces(&cross).unwrap(), cube);
        // Build the vertical cross by hand: -Z rotated 180 degrees below -Y.
        let mut v = RgbaF32 { width: 9, height: 12, texels: vec![0.0; 9 * 12 * 4] };
        for (f, (col, row, rot)) in cross_layout(true).into_iter().enumerate() {
            for y in 0..n {
                for x in 0..n {
                    let (sx, sy) = if rot { (n - 1 - x, n - 1 - y) } else { (x, y) };
                    let at = (((row * n + sy) * 9 + col * n + sx) * 4) as usize;
                    let i = ((y * n + x) * 4) as usize;
                    v.texels[at..at + 4].copy_from_slice(&cube.faces[f][i..i + 4]);
                }
            }
        }
        assert_eq!(cross_to_faces(&v).unwrap(), cube);
        assert!(cross_to_faces(&RgbaF32 { width: 10, height: 9, texels: vec![0.0; 360] }).unwrap_err().contains("4:3"));
    }

    #[test]
    fn converted_faces_hold_the_source_and_meet_at_their_edges() {
        // A source that is a smooth function of direction: each cube texel must hold it for
        // its own direction, and the faces must meet (seam ratio about 1).
        let (w, h) = (256u32, 128u32);
        let f = |d: DVec3| [0.5 + 0.5 * d.x, 0.5 + 0.5 * d.y, 0.5 + 0.5 * d.z, 1.0];
        let texels: Vec<f32> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .flat_map(|(x, y)| f(equirect_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64)).map(|c| c as f32))
            .collect();
        let cube = equirect_to_cube(&RgbaF32 { width: w, height: h, texels }, 16);
        for face in FACES {
            for (x, y) in [(0u32, 7u32), (15, 8), (4, 0), (11, 15)] {
                let (s, t) = ((x as f64 + 0.5) / 16.0, (y as f64 + 0.5) / 16.0);
                let want = f(direction(face, s, t).normalize());
                let at = ((y * 16 + x) * 4) as usize;
                for c in 0..3 {
                    let got = cube.faces[face.layer()][at + c] as f64;
                    assert!((got - want[c]).abs() < 0.02, "{face:?} ({x}, {y}) channel {c}: {got} vs {}", want[c]);
                }
            }
        }
        let ratio = seam_ratio(&cube);
        assert!((0.5..2.0).contains(&ratio), "a clean cube's seam ratio is about 1: {ratio}");
        // Turn one face upside down: its edges no longer meet their neighbours.
        let mut broken = cube.clone();
        let n = 16usize;
        let rows: Vec<Vec<f32>> = broken.faces[Face::PosZ.layer()].chunks(n * 4).map(<[f32]>::to_vec).collect();
        broken.faces[Face::PosZ.layer()] = rows.into_iter().rev().flatten().collect();
        let bad = seam_ratio(&broken);
        eprintln!("seam ratio: clean {ratio:.3}, one face flipped {bad:.3}");
        assert!(bad > 2.0 * ratio, "a flipped face must show at the seams: {bad} vs {ratio}");
    }
}
