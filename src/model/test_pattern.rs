//! The procedural test-pattern cube: six colours, a grid and each face's name, so that a
//! face in the wrong layer, upside down or mirrored shows at a glance.

use super::cubemap::FACES;
use super::face_bytes::FaceBytes;

/// Each face's colour in the test pattern, as 8-bit levels; opposite faces are complementary
/// (+X red, −X cyan, +Y green, −Y magenta, +Z blue, −Z yellow), so a wrong face shows.
const PATTERN_COLOURS: [[u8; 3]; 6] = [[200, 48, 48], [48, 200, 200], [48, 200, 48], [200, 48, 200], [48, 48, 200], [200, 200, 48]];

/// A 5×7 bitmap for the glyphs of face names, one row per byte, bit 4 the left column. Drawn
/// by hand: five glyphs do not warrant a font crate.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '+' => [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000],
        '-' => [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000],
        'X' => [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001],
        'Y' => [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100],
        _ => [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111], // 'Z'
    }
}

/// The procedural cube for looking at orientation: each face its own colour, a grid of 8×8
/// cells in half that colour, and the face's name (+X, −X, ...) in white, centred and upright
/// in the face image (top row first, as uploaded), as 8-bit levels like a decoded PNG. Faces
/// under 11 texels have no room for the name; under 8, no grid.
pub fn test_pattern(size: u32) -> FaceBytes {
    let n = size.max(1);
    // Two glyphs and a one-column gap (11 columns) across about half the face.
    let scale = n / 22;
    let (tw, th) = (11 * scale, 7 * scale);
    let (x0, y0) = ((n - tw) / 2, (n - th) / 2);
    let cell = n / 8;
    let mut bytes = Vec::with_capacity(6 * (n as usize) * (n as usize) * 4);
    for face in FACES {
        let name = [['+', '-'][face.layer() % 2], ['X', 'Y', 'Z'][face.layer() / 2]].map(glyph);
        let base = PATTERN_COLOURS[face.layer()];
        for y in 0..n {
            for x in 0..n {
                let in_text = scale > 0 && (x0..x0 + tw).contains(&x) && (y0..y0 + th).contains(&y);
                let lit = in_text && {
                    let (col, row) = ((x - x0) / scale, ((y - y0) / scale) as usize);
                    let (g, c) = (col / 6, col % 6);
                    c < 5 && name[g as usize][row] & (0b10000 >> c) != 0
                };
                let grid = cell > 0 && (x % cell == 0 || y % cell == 0);
                let rgb = if lit { [255; 3] } else if grid { base.map(|v| v / 2) } else { base };
                bytes.extend(rgb.iter().chain(&[255]));
            }
        }
    }
    FaceBytes { size: n, hdr: false, bytes }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::cubemap::Face;

    #[test]
    fn the_test_pattern_has_six_colours_and_upright_names() {
        let cube = test_pattern(64).to_f32();
        let texel = |f: &Vec<f32>, x: u32, y: u32| -> [u8; 3] {
            std::array::from_fn(|c| (f[((y * 64 + x) * 4) as usize + c] * 255.0).round() as u8)
        };
        let mut dominant = Vec::new();
        for face in &cube.faces {
            let mut counts = std::collections::HashMap::new();
            for y in 0..64 {
                for x in 0..64 {
                    *counts.entry(texel(face, x, y)).or_insert(0) += 1;
                }
            }
            dominant.push(counts.into_iter().max_by_key(|&(_, n)| n).unwrap().0);
        }
        assert_eq!(dominant, PATTERN_COLOURS.to_vec(), "each face is mostly its own colour");
        // The white name's bounding box, and the runs of white along one of its rows.
        let white = |f: &Vec<f32>| -> (u32, u32, u32, u32) {
            let lit: Vec<(u32, u32)> = (0..64).flat_map(|y| (0..64).map(move |x| (x, y))).filter(|&(x, y)| texel(f, x, y) == [255; 3]).collect();
            let xs = lit.iter().map(|p| p.0);
            let ys = lit.iter().map(|p| p.1);
            (xs.clone().min().unwrap(), xs.max().unwrap(), ys.clone().min().unwrap(), ys.max().unwrap())
        };
        let runs = |f: &Vec<f32>, y: u32| -> Vec<u32> {
            (0..64).filter(|&x| texel(f, x, y) == [255; 3] && (x == 0 || texel(f, x - 1, y) != [255; 3])).collect()
        };
        // "+Y": the Y's two arms are at the top and its stem at the bottom, so it is not upside down.
        let py = &cube.faces[Face::PosY.layer()];
        // (The + has nothing in its top and bottom rows.)
        let (_, _, top, bottom) = white(py);
        assert_eq!(runs(py, top).len(), 2, "two arms of the Y at the top");
        assert_eq!(runs(py, bottom).len(), 1, "one stem at the bottom");
        // "-Z": the Z's second row lights its rightmost column, so it is not mirrored.
        let nz = &cube.faces[Face::NegZ.layer()];
        let (_, right, top, _) = white(nz);
        let s = 64 / 22;
        assert_eq!(runs(nz, top + s), vec![right + 1 - s]);
        // Tiny faces still have their colour.
        assert_eq!(test_pattern(1).to_f32().faces[Face::NegY.layer()][..3], PATTERN_COLOURS[3].map(|v| v as f32 / 255.0));
    }
}
