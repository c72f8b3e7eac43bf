//! Environments: where a cube map's texels come from (an equirectangular image, six faces, a
//! cross or the procedural test pattern), how a scene shows it (skybox, exposure, rotation),
//! and how an object or a material looks it up. Decoding is here, on the CPU; converting an
//! equirectangular image into faces is the GPU's, with [`super::cubemap::equirect_to_cube`]
//! as its reference. No source is ever flipped: faces, crosses and equirectangular images are
//! all read top row first (see [`super::cubemap`] for the conventions).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DMat3;

use super::cubemap::{cross_texels, RgbaF32};
use super::face_bytes::{push_encoded, FaceBytes};
use super::test_pattern::test_pattern;
use crate::asset::image::{self, TexelImage, Texels};
use crate::asset::{AssetError, AssetRoot};

/// The largest finite f16. HDR texels are clamped to it because they upload as
/// `R16G16B16A16_SFLOAT`, where anything larger would become infinity.
pub const HDR_MAX: f32 = 65504.0;

/// Where an environment's texels come from.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum EnvironmentSource {
    /// An equirectangular image (HDR, EXR, PNG, JPEG), 2:1.
    Equirect(PathBuf),
    /// Six square face images in layer order +X, −X, +Y, −Y, +Z, −Z (px nx py ny pz nz).
    Faces([PathBuf; 6]),
    /// A horizontal (4:3) or vertical (3:4) cross, told by its aspect.
    Cross(PathBuf),
    /// The procedural [`test_pattern`] with faces of this size.
    TestPattern(u32),
}

impl EnvironmentSource {
    /// The file that messages name: the image, the first face, or `test_pattern`.
    pub fn path(&self) -> &Path {
        match self {
            Self::Equirect(p) | Self::Cross(p) => p,
            Self::Faces(f) => &f[0],
            Self::TestPattern(_) => Path::new("test_pattern"),
        }
    }
}

/// A decoded environment, not yet on the GPU.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvironmentImage {
    /// Rows from the top; for `hdr == false` values are the 8-bit values / 255 (still
    /// sRGB-encoded); for hdr, linear.
    Equirect {
        /// The texels.
        image: RgbaF32,
        /// Whether it came from an HDR or EXR file.
        hdr: bool,
    },
    /// Six square faces as they upload: 8-bit levels, or HDR half floats.
    Faces(FaceBytes),
}

impl EnvironmentImage {
    /// Whether the values are linear HDR (else 8-bit levels / 255).
    pub fn hdr(&self) -> bool {
        match self {
            Self::Equirect { hdr, .. } => *hdr,
            Self::Faces(f) => f.hdr,
        }
    }

    /// Bytes its texels hold in memory.
    pub fn held_bytes(&self) -> u64 {
        match self {
            Self::Faces(f) => f.bytes.len() as u64,
            Self::Equirect { image, .. } => image.texels.len() as u64 * 4,
        }
    }

    /// The cube's face size: the faces' own, or for an equirectangular image `size` if given,
    /// else half its height (at least 1), which keeps about its resolution at the equator.
    pub fn face_size(&self, size: Option<u32>) -> u32 {
        match self {
            Self::Faces(faces) => faces.size,
            Self::Equirect { image, .. } => size.unwrap_or((image.height / 2).max(1)),
        }
    }
}

/// A scene's environment: its source, how it is shown, and (after [`Environment::decode`])
/// its texels.
#[derive(Clone, Debug)]
pub struct Environment {
    /// Where the texels come from.
    pub source: EnvironmentSource,
    /// Face size when converting an equirectangular source (`None`: half its height, at least
    /// 1). Other sources have their own size.
    pub size: Option<u32>,
    /// Draw it behind the scene.
    pub skybox: bool,
    /// In stops: the colour is scaled by 2^exposure.
    pub exposure: f32,
    /// Degrees about +Y (see [`Environment::rotation`]).
    pub rotate_y: f64,
    /// The decoded source, filled by [`Environment::decode`].
    pub image: Option<Arc<EnvironmentImage>>,
}

impl Environment {
    /// `source` shown as a skybox, exposure 0, unrotated, not yet decoded.
    pub fn new(source: EnvironmentSource) -> Self {
        Self { source, size: None, skybox: true, exposure: 0.0, rotate_y: 0.0, image: None }
    }

    /// Decodes the source (files read once: a decoded environment is only checked again).
    /// `max_cube` caps the face size (the device's `maxImageDimensionCube`), `max_2d` the
    /// side of any image file read.
    pub fn decode(&mut self, max_cube: u32, max_2d: u32) -> Result<(), AssetError> {
        self.decode_with(max_cube, max_2d, &mut HashMap::new(), &AssetRoot::anywhere())
    }

    /// As [`Environment::decode`], reading files within `root`'s path policy.
    pub fn decode_in(&mut self, max_cube: u32, max_2d: u32, root: &AssetRoot) -> Result<(), AssetError> {
        self.decode_with(max_cube, max_2d, &mut HashMap::new(), root)
    }

    /// As [`Environment::decode`], sharing decoded sources through `cache`.
    pub(crate) fn decode_with(&mut self, max_cube: u32, max_2d: u32, cache: &mut Cache, root: &AssetRoot) -> Result<(), AssetError> {
        let image = decode_cached(&self.source, self.image.as_ref(), max_cube, max_2d, cache, root)?;
        let path = self.source.path();
        let size = image.face_size(self.size);
        if self.size == Some(0) {
            return Err(AssetError::new(path, None, "the environment's `size` must be at least 1"));
        }
        if size > max_cube {
            return Err(AssetError::new(path, None, format!("the cube's face size {size} is above {max_cube}, the largest face allowed (the device's maxImageDimensionCube is checked again at render)")));
        }
        self.image = Some(image);
        Ok(())
    }

    /// The cube face size this environment will have; `None` when that needs decoding first.
    pub fn face_size(&self) -> Option<u32> {
        match (&self.image, &self.source) {
            (Some(i), _) => Some(i.face_size(self.size)),
            (None, EnvironmentSource::TestPattern(n)) => Some(*n),
            (None, EnvironmentSource::Equirect(_)) => self.size,
            (None, _) => None,
        }
    }

    /// The environment's rotation about +Y by `rotate_y` degrees (right-handed: +90° takes −Z
    /// to −X), so what the unrotated map shows along d is seen along `rotation() * d`, and a
    /// lookup for a world direction w reads the map at `rotation().transpose() * w`. The angle
    /// is reduced mod 360 in f64 first, and quarter turns are exact, so 360 is exactly the
    /// identity and 90 maps axes onto axes (a skybox test looking along an axis stays there).
    pub fn rotation(&self) -> DMat3 {
        let deg = self.rotate_y.rem_euclid(360.0);
        let (sin, cos) = match deg {
            0.0 => (0.0, 1.0),
            90.0 => (1.0, 0.0),
            180.0 => (0.0, -1.0),
            270.0 => (-1.0, 0.0),
            _ => deg.to_radians().sin_cos(),
        };
        // glam's from_rotation_y, with the exact sine and cosine.
        DMat3::from_cols_array(&[cos, 0.0, -sin, 0.0, 1.0, 0.0, sin, 0.0, cos])
    }

    /// 2^exposure: the factor the environment's colour is multiplied by.
    pub fn exposure_scale(&self) -> f32 {
        self.exposure.exp2()
    }
}

/// How an object looks its environment up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvMode {
    /// Along `reflect(−V, N)`: a mirror.
    Reflect,
    /// Along `refract(−V, N, 1 / ior)`: glass.
    Refract,
    /// Schlick's Fresnel mix of the reflected and refracted lookups.
    Fresnel,
    /// Along the surface point's direction from the object's origin, in object space: the
    /// cube map as the object's own texture (a cube-mapped cube shows each face image on its
    /// face, as seen from outside).
    Position,
}

impl std::str::FromStr for EnvMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "reflect" => Ok(Self::Reflect),
            "refract" => Ok(Self::Refract),
            "fresnel" => Ok(Self::Fresnel),
            "position" => Ok(Self::Position),
            _ => Err(format!("unknown environment mode `{s}`; expected reflect, refract, fresnel or position")),
        }
    }
}

/// An object's use of the scene's environment (`[object.environment]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectEnvironment {
    /// Which lookup.
    pub mode: EnvMode,
    /// Index of refraction, for `Refract` and `Fresnel`.
    pub ior: f32,
    /// 1 shows only the environment, 0 only the Blinn-Phong terms.
    pub mix: f32,
    /// Pick a prefiltered mip by the material's `Ns` instead of a sharp lookup.
    pub glossy: bool,
    /// Light the diffuse term with the environment's irradiance (9 spherical-harmonic
    /// coefficients) instead of the scene's constant ambient.
    pub irradiance: bool,
}

impl ObjectEnvironment {
    /// `mode` with ior 1.5 (glass), mix 1 and sharp lookups.
    pub fn new(mode: EnvMode) -> Self {
        Self { mode, ior: 1.5, mix: 1.0, glossy: false, irradiance: false }
    }
}

impl Default for ObjectEnvironment {
    /// A perfect mirror.
    fn default() -> Self {
        Self::new(EnvMode::Reflect)
    }
}

/// A material's own environment, from MTL `refl` (see [`super::Material::environment`] for
/// how the MTL names map onto layers). It is reflected, like `Reflect`.
#[derive(Clone, Debug)]
pub struct MaterialEnvironment {
    /// Where the texels come from.
    pub source: EnvironmentSource,
    /// How much of the colour it is: the largest component of `Ks`, in [0, 1].
    pub mix: f32,
    /// The decoded source, filled when the scene is loaded.
    pub image: Option<Arc<EnvironmentImage>>,
}

impl PartialEq for MaterialEnvironment {
    /// Source and mix only: the image is what the source decodes to.
    fn eq(&self, other: &Self) -> bool {
        self.source == other.source && self.mix == other.mix
    }
}

impl MaterialEnvironment {
    /// `source` at `mix`, not yet decoded.
    pub fn new(source: EnvironmentSource, mix: f32) -> Self {
        Self { source, mix, image: None }
    }

    /// Decodes the source as [`Environment::decode`] does, at its own face size.
    pub fn decode(&mut self, max_cube: u32, max_2d: u32) -> Result<(), AssetError> {
        self.decode_with(max_cube, max_2d, &mut HashMap::new(), &AssetRoot::anywhere())
    }

    pub(crate) fn decode_with(&mut self, max_cube: u32, max_2d: u32, cache: &mut Cache, root: &AssetRoot) -> Result<(), AssetError> {
        let mut env = Environment { image: self.image.take(), ..Environment::new(self.source.clone()) };
        let result = env.decode_with(max_cube, max_2d, cache, root);
        self.image = env.image;
        result
    }

    /// The cube face size, once decoded.
    pub fn face_size(&self) -> Option<u32> {
        self.image.as_ref().map(|i| i.face_size(None))
    }
}

/// Decoded sources by source, so a file that several materials name is read once.
pub(crate) type Cache = HashMap<EnvironmentSource, Arc<EnvironmentImage>>;

fn decode_cached(
    source: &EnvironmentSource,
    have: Option<&Arc<EnvironmentImage>>,
    max_cube: u32,
    max_2d: u32,
    cache: &mut Cache,
    root: &AssetRoot,
) -> Result<Arc<EnvironmentImage>, AssetError> {
    if let Some(i) = have.or_else(|| cache.get(source)) {
        return Ok(i.clone());
    }
    let image = Arc::new(decode_source(source, max_cube, max_2d, root)?);
    cache.insert(source.clone(), image.clone());
    Ok(image)
}

/// Replaces what an f16 upload cannot hold: NaN and negatives by 0, +∞ and values above
/// [`HDR_MAX`] by it. Returns how many values were replaced.
pub fn sanitize_hdr(values: &mut [f32]) -> usize {
    let mut n = 0;
    for v in values {
        let c = if v.is_nan() || *v < 0.0 { 0.0 } else { v.min(HDR_MAX) };
        // NaN != anything, so it counts; −0 == 0 stays, as f16 holds it.
        if c != *v {
            n += 1;
            *v = c;
        }
    }
    n
}

/// A decoded file as f32 texels: 8-bit levels / 255, or sanitized HDR (with one warning).
fn to_f32(path: &Path, img: TexelImage) -> (RgbaF32, bool) {
    let (width, height) = (img.width, img.height);
    let (texels, hdr) = match img.texels {
        Texels::Rgba8(b) => (b.into_iter().map(|v| v as f32 / 255.0).collect(), false),
        Texels::Rgba32F(f) => (sanitized(path, f), true),
    };
    (RgbaF32 { width, height, texels }, hdr)
}

/// HDR values with what an f16 cannot hold clamped, and one warning if any were.
fn sanitized(path: &Path, mut f: Vec<f32>) -> Vec<f32> {
    let n = sanitize_hdr(&mut f);
    if n > 0 {
        log::warn!("{}: {n} HDR values were NaN, negative, infinite or above {HDR_MAX}; clamped to 0..={HDR_MAX}", path.display());
    }
    f
}

/// A decoded cross split into faces as they upload, one copy of each texel: 8-bit levels are
/// moved as bytes, never widened to f32.
fn cross_faces(path: &Path, img: TexelImage) -> Result<FaceBytes, String> {
    let (size, at) = cross_texels(img.width, img.height)?;
    let hdr = matches!(img.texels, Texels::Rgba32F(_));
    let mut bytes = Vec::with_capacity(6 * size as usize * size as usize * FaceBytes::texel_bytes(hdr));
    match img.texels {
        Texels::Rgba8(b) => at.for_each(|i| bytes.extend_from_slice(&b[4 * i..4 * i + 4])),
        Texels::Rgba32F(f) => {
            let f = sanitized(path, f);
            at.for_each(|i| push_encoded(&mut bytes, &f[4 * i..4 * i + 4], true));
        }
    }
    Ok(FaceBytes { size, hdr, bytes })
}

/// Appends one decoded face file as it uploads; returns whether it is HDR.
fn push_face(path: &Path, img: TexelImage, bytes: &mut Vec<u8>) -> bool {
    match img.texels {
        Texels::Rgba8(b) => {
            bytes.extend_from_slice(&b);
            false
        }
        Texels::Rgba32F(f) => {
            push_encoded(bytes, &sanitized(path, f), true);
            true
        }
    }
}

fn decode_source(source: &EnvironmentSource, max_cube: u32, max_2d: u32, root: &AssetRoot) -> Result<EnvironmentImage, AssetError> {
    let err = |p: &Path, m: String| AssetError::new(p, None, m);
    let over = |p: &Path, n: u32| err(p, format!("the face size {n} is above {max_cube}, the largest cube face allowed"));
    match source {
        EnvironmentSource::TestPattern(n) => {
            if *n == 0 || *n > max_cube {
                return Err(err(source.path(), format!("`test_pattern` needs a face size in 1..={max_cube}, got {n}")));
            }
            let what = format!("`test_pattern` {n}");
            root.budget.check(what, &[(6, "faces"), (*n as u64 * *n as u64, "texels"), (4, "bytes (RGBA8)")]).map_err(|e| err(source.path(), e.to_string()))?;
            Ok(EnvironmentImage::Faces(test_pattern(*n)))
        }
        EnvironmentSource::Equirect(p) => {
            let (image, hdr) = to_f32(p, image::load_in(p, max_2d, root)?);
            let (w, h) = (image.width, image.height);
            if w != 2 * h {
                let off = (w as f64 / (2.0 * h as f64) - 1.0).abs();
                if off > 0.01 + 1e-12 {
                    return Err(err(p, format!("an equirectangular image is 2:1 (width = 2 × height); this one is {w}x{h}")));
                }
                log::warn!("{}: the equirectangular image is {w}x{h}, not exactly 2:1; used as it is", p.display());
            }
            Ok(EnvironmentImage::Equirect { image, hdr })
        }
        EnvironmentSource::Cross(p) => {
            let faces = cross_faces(p, image::load_in(p, max_2d, root)?).map_err(|m| err(p, m))?;
            if faces.size > max_cube {
                return Err(over(p, faces.size));
            }
            Ok(EnvironmentImage::Faces(faces))
        }
        EnvironmentSource::Faces(paths) => {
            let mut first: Option<(&Path, u32, bool)> = None;
            let mut bytes = Vec::new();
            for p in paths {
                let image = image::load_in(p, max_2d.max(max_cube), root)?;
                let (w, h, hdr) = (image.width, image.height, matches!(image.texels, Texels::Rgba32F(_)));
                if w != h {
                    return Err(err(p, format!("a cube face must be square; this one is {w}x{h}")));
                }
                match first {
                    None => {
                        if w > max_cube {
                            return Err(over(p, w));
                        }
                        first = Some((p, w, hdr));
                        bytes.reserve_exact(6 * w as usize * w as usize * FaceBytes::texel_bytes(hdr));
                    }
                    Some((f, n, _)) if n != w => {
                        return Err(err(p, format!("all faces must be the same size: this one is {w}x{w}, {} is {n}x{n}", f.display())));
                    }
                    Some((f, _, was)) if was != hdr => {
                        let kind = |h: bool| if h { "HDR" } else { "8-bit" };
                        return Err(err(p, format!("this face is {} but {} is {}; all six must be one or the other", kind(hdr), f.display(), kind(was))));
                    }
                    Some(_) => {}
                }
                push_face(p, image, &mut bytes);
            }
            let (_, size, hdr) = first.expect("six faces");
            Ok(EnvironmentImage::Faces(FaceBytes { size, hdr, bytes }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::cubemap::{faces_to_cross, FACES};

    /// A fresh folder under the system temp dir, unique to this test.
    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ashlar-env-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn png(path: &Path, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> PathBuf {
        ::image::RgbaImage::from_fn(w, h, |x, y| ::image::Rgba(f(x, y))).save(path).unwrap();
        path.to_path_buf()
    }

    fn exr(path: &Path, w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 4]) -> PathBuf {
        ::image::Rgba32FImage::from_fn(w, h, |x, y| ::image::Rgba(f(x, y))).save(path).unwrap();
        path.to_path_buf()
    }

    fn err_of(source: EnvironmentSource) -> String {
        let mut e = Environment::new(source);
        e.decode(64, 1024).unwrap_err().to_string()
    }

    fn six(d: &Path, sizes: [u32; 6]) -> [PathBuf; 6] {
        std::array::from_fn(|i| png(&d.join(format!("{}.png", FACES[i].stem())), sizes[i], sizes[i], |_, _| [i as u8 * 40, 0, 0, 255]))
    }

    #[test]
    fn faces_decode_in_layer_order_as_levels_over_255() {
        let d = dir("faces");
        let mut e = Environment::new(EnvironmentSource::Faces(six(&d, [4; 6])));
        assert_eq!(e.face_size(), None);
        e.decode(64, 256).unwrap();
        assert_eq!(e.face_size(), Some(4));
        let Some(EnvironmentImage::Faces(faces)) = e.image.as_deref() else { panic!("{:?}", e.image) };
        assert!(!faces.hdr);
        for i in 0..6 {
            assert_eq!(faces.face(i)[..4], [i as u8 * 40, 0, 0, 255]);
        }
    }

    #[test]
    fn bad_faces_are_errors_naming_the_file() {
        let d = dir("bad-faces");
        let e = err_of(EnvironmentSource::Faces(six(&d, [4, 4, 4, 8, 4, 4])));
        assert!(e.contains("ny.png") && e.contains("8x8") && e.contains("4x4"), "{e}");
        let mut faces = six(&d, [4; 6]);
        faces[2] = png(&d.join("wide.png"), 8, 4, |_, _| [0; 4]);
        let e = err_of(EnvironmentSource::Faces(faces.clone()));
        assert!(e.contains("wide.png") && e.contains("square") && e.contains("8x4"), "{e}");
        faces[2] = exr(&d.join("py.exr"), 4, 4, |_, _| [1.0; 4]);
        let e = err_of(EnvironmentSource::Faces(faces));
        assert!(e.contains("py.exr") && e.contains("HDR") && e.contains("8-bit"), "{e}");
        let e = err_of(EnvironmentSource::Faces(six(&d, [128; 6])));
        assert!(e.contains("px.png") && e.contains("128") && e.contains("above 64"), "{e}");
        let e = err_of(EnvironmentSource::Faces(std::array::from_fn(|_| d.join("missing.png"))));
        assert!(e.contains("missing.png"), "{e}");
    }

    #[test]
    fn crosses_split_by_aspect_and_others_are_refused() {
        let d = dir("cross");
        let cube = test_pattern(8).to_f32();
        let cross = faces_to_cross(&cube);
        let level = |v: f32| (v * 255.0).round() as u8;
        let at = |x: u32, y: u32| std::array::from_fn(|c| level(cross.texels[((y * cross.width + x) * 4) as usize + c]));
        let p = png(&d.join("cross.png"), cross.width, cross.height, at);
        let mut e = Environment::new(EnvironmentSource::Cross(p));
        e.decode(64, 256).unwrap();
        let Some(EnvironmentImage::Faces(faces)) = e.image.as_deref() else { panic!() };
        // The unused cells of a cross are transparent; every face cell came back whole.
        assert_eq!(faces, &test_pattern(8));
        let e = err_of(EnvironmentSource::Cross(png(&d.join("square.png"), 12, 12, |_, _| [0; 4])));
        assert!(e.contains("square.png") && e.contains("12x12") && e.contains("4:3"), "{e}");
        let e = err_of(EnvironmentSource::Cross(png(&d.join("big.png"), 260, 195, |_, _| [0; 4])));
        assert!(e.contains("big.png") && e.contains("above 64"), "{e}");
    }

    #[test]
    fn equirect_is_two_to_one_within_one_percent() {
        let d = dir("equirect");
        let p = exr(&d.join("sky.exr"), 16, 8, |x, _| [x as f32, 2.0, 3.0, 1.0]);
        let mut e = Environment::new(EnvironmentSource::Equirect(p.clone()));
        e.decode(64, 256).unwrap();
        assert_eq!(e.face_size(), Some(4), "half the height");
        let Some(EnvironmentImage::Equirect { image, hdr: true }) = e.image.as_deref() else { panic!() };
        assert_eq!((image.width, image.height, image.texels[4]), (16, 8, 1.0));
        e.size = Some(32);
        assert_eq!(e.face_size(), Some(32));
        e.decode(64, 256).unwrap();
        e.size = Some(65);
        assert!(e.decode(64, 256).unwrap_err().to_string().contains("above 64"));
        e.size = Some(0);
        assert!(e.decode(64, 256).unwrap_err().to_string().contains("sky.exr"));
        // 201x100 is 0.5% off: a warning. 210x100 is not an equirectangular image.
        Environment::new(EnvironmentSource::Equirect(png(&d.join("near.png"), 201, 100, |_, _| [0; 4]))).decode(64, 256).unwrap();
        let e = err_of(EnvironmentSource::Equirect(png(&d.join("off.png"), 210, 100, |_, _| [0; 4])));
        assert!(e.contains("off.png") && e.contains("2:1") && e.contains("210x100"), "{e}");
    }

    #[test]
    fn hdr_values_an_f16_cannot_hold_are_clamped() {
        let mut v = [f32::NAN, -1.0, f32::INFINITY, 1e6, 65504.0, 2.5, 0.0, -0.0, f32::NEG_INFINITY];
        assert_eq!(sanitize_hdr(&mut v), 5);
        assert_eq!(v, [0.0, 0.0, HDR_MAX, HDR_MAX, HDR_MAX, 2.5, 0.0, 0.0, 0.0]);
        let d = dir("nan");
        let p = exr(&d.join("bad.exr"), 4, 2, |x, _| [[f32::NAN, f32::INFINITY, -3.0, 7.0][x as usize], 1.0, 1.0, 1.0]);
        let mut e = Environment::new(EnvironmentSource::Equirect(p));
        e.decode(64, 256).unwrap();
        let Some(EnvironmentImage::Equirect { image, .. }) = e.image.as_deref() else { panic!() };
        let reds: Vec<f32> = image.texels.chunks(4).take(4).map(|t| t[0]).collect();
        assert_eq!(reds, [0.0, HDR_MAX, 0.0, 7.0]);
    }

    #[test]
    fn test_pattern_sources_and_their_limits() {
        let mut e = Environment::new(EnvironmentSource::TestPattern(16));
        assert_eq!(e.face_size(), Some(16));
        e.decode(64, 256).unwrap();
        assert!(matches!(e.image.as_deref(), Some(EnvironmentImage::Faces(FaceBytes { hdr: false, .. }))));
        for n in [0, 65] {
            let m = err_of(EnvironmentSource::TestPattern(n));
            assert!(m.contains("test_pattern") && m.contains("1..=64"), "{m}");
        }
    }

    #[test]
    fn decoding_reads_each_source_once() {
        let d = dir("once");
        let p = png(&d.join("sky.png"), 8, 4, |_, _| [9; 4]);
        let mut cache = Cache::new();
        let mut a = MaterialEnvironment::new(EnvironmentSource::Equirect(p.clone()), 0.5);
        let mut b = a.clone();
        a.decode_with(64, 256, &mut cache, &AssetRoot::anywhere()).unwrap();
        std::fs::remove_file(&p).unwrap();
        b.decode_with(64, 256, &mut cache, &AssetRoot::anywhere()).unwrap();
        assert!(Arc::ptr_eq(a.image.as_ref().unwrap(), b.image.as_ref().unwrap()));
        a.decode(64, 256).unwrap();
        assert_eq!(a.face_size(), Some(2));
        assert_eq!(a, MaterialEnvironment::new(EnvironmentSource::Equirect(p), 0.5), "the image is not compared");
    }

    #[test]
    fn rotation_is_about_y_and_exact_at_whole_turns() {
        let mut e = Environment::new(EnvironmentSource::TestPattern(1));
        for deg in [0.0, 360.0, -360.0, 720.0, 3600.0] {
            e.rotate_y = deg;
            assert_eq!(e.rotation(), DMat3::IDENTITY, "{deg}");
        }
        e.rotate_y = 90.0;
        assert_eq!(e.rotation() * glam::DVec3::NEG_Z, glam::DVec3::NEG_X);
        e.rotate_y = 30.0;
        let want = DMat3::from_rotation_y(30f64.to_radians());
        assert!(e.rotation().abs_diff_eq(want, 1e-15));
        e.rotate_y = 390.0;
        assert!(e.rotation().abs_diff_eq(want, 1e-12));
        e.exposure = -2.0;
        assert_eq!(e.exposure_scale(), 0.25);
        assert_eq!("Fresnel".parse::<EnvMode>(), Ok(EnvMode::Fresnel));
        assert!("mirror".parse::<EnvMode>().unwrap_err().contains("reflect, refract, fresnel or position"));
        assert_eq!(ObjectEnvironment::default(), ObjectEnvironment { mode: EnvMode::Reflect, ior: 1.5, mix: 1.0, glossy: false, irradiance: false });
    }
}
