//! Six cube faces held as the bytes they upload as, rather than as f32: 4 bytes a texel for
//! 8-bit sources, 8 (half floats) for HDR, a quarter or a half of [`CubeFaces`]. A cube from
//! faces, a cross or the test pattern is held this way from decode to upload, which is what
//! keeps a large cube's peak memory near its own size.

use super::cubemap::CubeFaces;

/// Six square faces, layer after layer (+X, −X, +Y, −Y, +Z, −Z), each top row first, RGBA.
/// 8-bit: the levels as a PNG holds them (sRGB-encoded colour, linear alpha). HDR: linear
/// half floats, little-endian.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FaceBytes {
    /// Texels per side.
    pub size: u32,
    /// Half floats (`R16G16B16A16_SFLOAT`) rather than 8-bit levels (`R8G8B8A8_SRGB`).
    pub hdr: bool,
    /// 6 × `size`² texels.
    pub bytes: Vec<u8>,
}

impl FaceBytes {
    /// Bytes a texel: 8 for HDR, else 4.
    pub fn texel_bytes(hdr: bool) -> usize {
        if hdr {
            8
        } else {
            4
        }
    }

    /// Encodes f32 faces: for 8-bit, levels / 255 (rounded, clamped to 0..=1); for HDR, linear.
    pub fn from_f32(cube: &CubeFaces, hdr: bool) -> Self {
        let mut bytes = Vec::with_capacity(6 * cube.size as usize * cube.size as usize * Self::texel_bytes(hdr));
        for face in &cube.faces {
            push_encoded(&mut bytes, face, hdr);
        }
        Self { size: cube.size, hdr, bytes }
    }

    /// Face `layer`'s bytes.
    pub fn face(&self, layer: usize) -> &[u8] {
        let n = self.size as usize * self.size as usize * Self::texel_bytes(self.hdr);
        &self.bytes[layer * n..(layer + 1) * n]
    }

    /// Face `layer` as f32: 8-bit levels / 255 (still sRGB-encoded), or linear HDR.
    pub fn face_f32(&self, layer: usize) -> Vec<f32> {
        let face = self.face(layer);
        if self.hdr {
            face.chunks_exact(2).map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()).collect()
        } else {
            face.iter().map(|&v| v as f32 / 255.0).collect()
        }
    }

    /// Every face as f32 (see [`FaceBytes::face_f32`]).
    pub fn to_f32(&self) -> CubeFaces {
        CubeFaces { size: self.size, faces: std::array::from_fn(|l| self.face_f32(l)) }
    }
}

/// Appends `values` encoded as [`FaceBytes`] holds them.
pub(crate) fn push_encoded(out: &mut Vec<u8>, values: &[f32], hdr: bool) {
    if hdr {
        out.extend(values.iter().flat_map(|&v| half::f16::from_f32(v).to_le_bytes()));
    } else {
        out.extend(values.iter().map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_round_trip_through_their_bytes() {
        let n = 3u32;
        let cube = CubeFaces { size: n, faces: std::array::from_fn(|l| (0..n * n * 4).map(|i| ((l * 36 + i as usize) % 256) as f32 / 255.0).collect()) };
        let ldr = FaceBytes::from_f32(&cube, false);
        assert_eq!(ldr.bytes.len(), 6 * 9 * 4);
        assert_eq!(ldr.face(2)[0], 72);
        assert_eq!(ldr.to_f32(), cube, "8-bit levels come back exactly");
        let hdr = CubeFaces { size: n, faces: std::array::from_fn(|l| (0..n * n * 4).map(|i| l as f32 * 100.0 + i as f32 * 0.5).collect()) };
        let h = FaceBytes::from_f32(&hdr, true);
        assert_eq!(h.bytes.len(), 6 * 9 * 8);
        assert_eq!(h.to_f32(), hdr, "values a half float holds come back exactly");
    }
}
