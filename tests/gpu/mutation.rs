//! The fuzz targets' idea inside the ordinary test suite: a deterministic mutation test over
//! OBJ, MTL, scene TOML and image files. A fixed-seed PRNG mutates valid seed files (byte
//! flips, inserts, deletes, duplicated or dropped lines, splices of two seeds, numbers
//! replaced by huge, NaN, negative or empty ones, header fields set to extremes, truncation),
//! writes each case into a temporary folder and loads it through the library. Every case must
//! end in success or a typed error whose text names a file of the case; a panic fails the test
//! and leaves the input in `target/mutation-failures/`.
//!
//! Long runs belong to cargo-fuzz (`fuzz/`, see the README's `### Fuzzing`). Here,
//! `ASHLAR_MUTATION_CASES=N` runs N cases per kind, `ASHLAR_MUTATION_SEED=S` another seed, and
//! `ASHLAR_MUTATION_VERBOSE=1` prints the commonest error messages of each kind.
//! No GPU: nothing here makes a Vulkan context.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use ashlar::asset::obj::{self, ObjOptions};
use ashlar::asset::AssetError;
use ashlar::model::Mesh;

const SEED: u64 = 0x6173_686c_6172_2d39; // "ashlar-9"

/// Cases per kind; the four kinds run as four tests, in parallel on two cores.
const OBJ_CASES: usize = 8000;
const MTL_CASES: usize = 4000;
const SCENE_CASES: usize = 8000;
const IMAGE_CASES: usize = 6000;

// ---------------------------------------------------------------------------------------------
// PRNG: SplitMix64, so the cases are the same on every machine and every run.

struct Rng(u64);

impl Rng {
    fn for_case(kind: u64, case: usize) -> Rng {
        let seed = std::env::var("ASHLAR_MUTATION_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(SEED);
        let mut r = Rng(seed ^ kind.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (case as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
        r.next();
        r
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

// ---------------------------------------------------------------------------------------------
// Seeds.

const OBJ_SEEDS: &[&str] = &[
    // Cube with v/vt/vn, mtllib, usemtl, objects and groups.
    "# cube\nmtllib m.mtl\no Cube\nv 1 1 -1\nv 1 -1 -1\nv 1 1 1\nv 1 -1 1\nv -1 1 -1\nv -1 -1 -1\nv -1 1 1\nv -1 -1 1\n\
vt 0.625 0.5\nvt 0.875 0.5\nvt 0.875 0.75\nvt 0.625 0.75\nvt 0.375 0.75\nvt 0.375 1\nvt 0.625 1\n\
vn 0 1 0\nvn 0 0 1\nvn -1 0 0\nvn 0 -1 0\nvn 1 0 0\nvn 0 0 -1\n\
g top\nusemtl red\ns 1\nf 1/1/1 5/2/1 7/3/1 3/4/1\ng side\nf 4/5/2 3/4/2 7/6/2 8/7/2\n\
usemtl orange\nf 8/1/3 7/2/3 5/3/3 6/4/3\nf 6/5/4 2/6/4 4/7/4 8/1/4\nf 2/2/5 1/3/5 3/4/5 4/5/5\nf 6/6/6 5/7/6 1/1/6 2/2/6\n",
    // Negative (relative) indices, v//vn, v/vt, polygons, a concave face, continuations.
    "mtllib m.mtl\nv 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 1 0\nv 0 2 0\nvn 0 0 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvt 0 1\n\
usemtl red\nf -5/-5 -4/-4 -3/-3 -2/-2 -1/-1\ng back\nf -1//-1 -2//-1 \\\n -3//-1\nusemtl missing\nf 1 2 3 # a comment\n\
o second\nv 0 0 1 1.0\nv 1 0 1\nv 1 1 1\nvt 0.25\nf -3/-1 -2/-1 -1/-1\nl 1 2\np 3\n",
    // The seed's square, as the README's quad.
    "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
    // Mixed faces (some corners without vt or vn), a hexagon, a non-planar quad, two mtllibs.
    "mtllib m.mtl other\\ name.mtl\nv 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 1 2 0\nv 0 2 0\nv -0.5 1 0\nv 0 0 1\n\
vn 0 0 1\nvt 0 0\nvt 1 1\nusemtl orange\nf 1/1/1 2/2 3 4//1 5 6\nf 1 2 7\nf 2 3 4 7\nf 1 1 2\n",
];

/// The MTL beside every OBJ case (and the base of the MTL kind's seeds).
const MTL_BASE: &str = "newmtl red\nKa 0.1 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\nd 1\nillum 2\n\
map_Kd -s 2 2 -o 0.5 0 -clamp on tex.png\nnewmtl orange\nKd 1 0.5 0\nTr 0.25\n";

const MTL_SEEDS: &[&str] = &[
    MTL_BASE,
    "# every option\nnewmtl red\nKa 0.2\nKd 0.6 0.6 0.6\nKs 1 1 1\nKe 0 0 0\nNs 96.078431\nNi 1.5\nd -halo 0.5\nillum 4\n\
map_Ka -o 0.1 0.2 0.3 tex.png\nmap_Kd -s 2 2 -o 0.5 0 -clamp on -blendu off -blendv on -cc off tex.png\n\
map_Ks tex.png -mm 0.1 0.9\nmap_Ns -imfchan r -texres 512 tex.png\nmap_d -boost 1.5 tex.png\n\
map_bump -bm 0.5 -imfchan l tex.png\nbump tex.png\nnorm -colorspace linear tex.png\ndisp -t 0.1 0.1 0 tex.png\n\
refl -type sphere tex.png\nnewmtl orange\nKd 1 0.5 0\nmap_Kd textures\\tex with  spaces.png\n",
    "newmtl red\nKa spectral ident.rfl 1\nKd xyz 0.5 0.5 0.5\nKs 0.0 0.0 0.0\nTr 0.1\nPr 0.5\nsharpness 60\n\
map_Kd -o 0.5 0 tex.png -s 2 2\nnewmtl orange\nKd 1 0.5 0\nillum 1\nnewmtl unused\nKd 0 0 1\n",
];

/// The OBJ beside every MTL case: it uses both materials.
const MTL_OBJ: &str = "mtllib case.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
usemtl red\nf 1/1 2/2 3/3\nusemtl orange\nf 1/1 3/3 4/4\n";

/// The quad OBJ and MTL beside every scene case.
const SCENE_OBJ: &str = "mtllib quad.mtl\nv -0.7 -0.7 0\nv 0.7 -0.7 0\nv 0.7 0.7 0\nv -0.7 0.7 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl brick\nf 1/1 2/2 3/3 4/4\n";
const SCENE_MTL: &str = "newmtl brick\nKd 1 1 1\nmap_Kd -s 1 1 tex.png\n";

const SCENE_SEEDS: &[&str] = &[
    // The README's example, with a file mesh and a file texture with levels.
    "ambient = [0.1, 0.1, 0.1]\n[output]\nsize = [512, 512]\nsamples = 4\nbackground = [0.05, 0.05, 0.08]\n\
[camera]\neye = [3.0, 2.5, 4.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov_y = 45.0\n\
[[light]]\ndirection = [-0.4, -1.0, -0.6]\ncolor = [1.0, 1.0, 1.0]\n\
[[object]]\nmesh = \"quad.obj\"\ntranslate = [0.0, 0.0, 0.0]\nrotate = [0.0, 45.0, 0.0]\nscale = 2.0\n\
[[object.texture]]\nsource = \"tex.png\"\nflip_y = true\nmag_filter = \"NEAREST\"\nmin_filter = \"LINEAR_MIPMAP_LINEAR\"\n\
anisotropy = 8\nwrap = [\"repeat\", \"clamp\"]\nlevels = [\"l1.png\", \"l2.png\"]\n",
    // Built-in quad, procedural sources, every texture key.
    "[output]\nsize = [64, 32]\nsamples = 1\n[[object]]\nmesh = \"quad\"\nunlit = true\n\
rotate = { axis = [0.0, 1.0, 0.0], degrees = 45.0 }\nscale = [1.0, 2.0, 0.5]\n\
[[object.texture]]\nsource = { checkerboard = { size = 64, rows = 8, cols = 8 } }\nmag_filter = \"linear\"\n\
min_filter = \"nearest_mipmap_nearest\"\nwrap = \"mirror\"\nuv_scale = [4.0, 4.0]\nuv_offset = [0.5, 0.0]\n\
combine = \"modulate\"\nlod_bias = 0.5\nmin_lod = 0.0\nmax_lod = 4.0\ncolor_space = \"linear\"\n\
[[object.texture]]\nsource = { color = [1.0, 0.5, 0.25, 1.0] }\ncombine = \"decal\"\nflip_y = false\n\
wrap = [\"clamp\", \"repeat\", \"mirror\"]\n",
    // Several objects and lights, built-ins.
    "ambient = [0.2, 0.2, 0.2]\n[[light]]\ndirection = [0.0, -1.0, 0.0]\n[[light]]\ndirection = [1.0, 0.0, 0.0]\n\
color = [0.5, 0.5, 1.0]\n[[object]]\nmesh = \"cube\"\ntranslate = [-1.5, 0.0, 0.0]\n\
[[object]]\nmesh = \"sphere\"\ntranslate = [1.5, 0.0, 0.0]\nscale = 0.5\n[[object.texture]]\nsource = \"tex.png\"\n\
combine = \"add\"\n[[object]]\nmesh = \"plane\"\nrotate = [90.0, 0.0, 0.0]\n",
    // Minimal, inline tables and literal strings.
    "object = [{ mesh = 'quad.obj', texture = [{ source = 'l1.png', levels = [{ color = [0.0, 0.0, 0.0, 1.0] }] }] }]\n\
camera = { eye = [0.0, 0.0, 3.0], target = [0.0, 0.0, 0.0] }\n",
];

/// Small valid images of every format the loader reads (`image` crate encoders), with extension.
fn image_seeds() -> Vec<(&'static str, Vec<u8>)> {
    use image::{DynamicImage, ImageBuffer, ImageFormat};
    let rgba = DynamicImage::ImageRgba8(ImageBuffer::from_fn(5, 3, |x, y| image::Rgba([x as u8 * 50, y as u8 * 80, 128, 200])));
    let rgb = DynamicImage::ImageRgb8(ImageBuffer::from_fn(4, 4, |x, y| image::Rgb([x as u8 * 60, y as u8 * 60, 7])));
    let luma = DynamicImage::ImageLuma8(ImageBuffer::from_fn(3, 7, |x, y| image::Luma([(x * 7 + y * 30) as u8])));
    let la = DynamicImage::ImageLumaA8(ImageBuffer::from_fn(2, 2, |x, y| image::LumaA([(x * 100) as u8, (y * 200) as u8])));
    let rgba16 = DynamicImage::ImageRgba16(ImageBuffer::from_fn(2, 3, |x, y| image::Rgba([x as u16 * 9000, y as u16 * 9000, 1, 65535])));
    let rgb32f = DynamicImage::ImageRgb32F(ImageBuffer::from_fn(3, 2, |x, y| image::Rgb([x as f32, y as f32 * 0.5, 2.0])));
    let enc = |img: &DynamicImage, f: ImageFormat| {
        let mut c = Cursor::new(Vec::new());
        img.write_to(&mut c, f).expect("encode a seed image");
        c.into_inner()
    };
    let mut raw_tga = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::tga::TgaEncoder::new(&mut raw_tga).disable_rle(),
        rgba.as_bytes(),
        5,
        3,
        image::ExtendedColorType::Rgba8,
    )
    .expect("encode a seed image");
    vec![
        ("png", enc(&rgba, ImageFormat::Png)),
        ("png", enc(&rgb, ImageFormat::Png)),
        ("png", enc(&luma, ImageFormat::Png)),
        ("png", enc(&la, ImageFormat::Png)),
        ("png", enc(&rgba16, ImageFormat::Png)),
        ("gif", enc(&rgba, ImageFormat::Gif)),
        ("gif", enc(&rgb.to_rgba8().into(), ImageFormat::Gif)),
        ("bmp", enc(&rgb, ImageFormat::Bmp)),
        ("bmp", enc(&rgba, ImageFormat::Bmp)),
        ("bmp", enc(&luma, ImageFormat::Bmp)),
        ("tga", enc(&rgba, ImageFormat::Tga)),
        ("tga", enc(&luma, ImageFormat::Tga)),
        ("tga", raw_tga),
        ("jpg", enc(&rgb, ImageFormat::Jpeg)),
        ("jpg", enc(&luma, ImageFormat::Jpeg)),
        ("hdr", enc(&rgb32f, ImageFormat::Hdr)),
    ]
}

fn png_bytes(w: u32, h: u32) -> Vec<u8> {
    let img = image::DynamicImage::ImageRgba8(image::ImageBuffer::from_fn(w, h, |x, y| image::Rgba([(x * 40) as u8, (y * 40) as u8, 90, 255])));
    let mut c = Cursor::new(Vec::new());
    img.write_to(&mut c, image::ImageFormat::Png).expect("encode a seed image");
    c.into_inner()
}

// ---------------------------------------------------------------------------------------------
// Mutations.

/// Replacements for a number: huge, NaN, infinite, negative, out of every integer range, empty.
const NUMBERS: &[&str] = &[
    "", "0", "-0", "-1", "1e39", "-1e39", "3.4028236e38", "3e38", "-3e38", "1e-45", "1e-40", "NaN", "nan", "-nan",
    "inf", "-inf", "infinity", "4294967295", "4294967296", "-4294967296", "2147483648", "-2147483649",
    "18446744073709551616", "99999999999999999999999999", "16384", "16385", "65536", "0.0000000001", "1.5.2", "+5",
    "0x10", "1_000", "-", ".", "e5", "1e", "9e9999",
];

/// Tokens worth inserting, per text kind.
const OBJ_TOKENS: &[&str] = &[
    "f ", "v ", "vt ", "vn ", "/", "//", "-", " ", "\\\n", "\\", "\n", "mtllib ", "usemtl ", "g ", "o ", "s off\n",
    "#", "\0", "\r\n", "0", "-0", "-99", "4294967295", "m.mtl", "tex.png", "../", "/etc/passwd", "C:\\x", "\u{feff}",
    "\u{fffd}", "\t",
];
const MTL_TOKENS: &[&str] = &[
    "newmtl ", "map_Kd ", "map_bump ", "bump ", "norm ", "refl ", "Kd ", "Ka ", "Ns ", "d ", "Tr ", "illum ", "-s ",
    "-o ", "-t ", "-clamp ", "-mm ", "-bm ", "-boost ", "-texres ", "-imfchan ", "-type ", "-colorspace ", "on", "off",
    "..", "../", "/", "\\", " ", "\n", "#", "\0", "spectral ", "xyz ", "-halo ", "tex.png", "case.mtl", "\t",
];
const TOML_TOKENS: &[&str] = &[
    "[", "]", "[[object]]\n", "[[object.texture]]\n", "[[light]]\n", "[output]\n", "[camera]\n", "{", "}", "=", "\"",
    "'", "'''", "\"\"\"", ",", ".", "\n", "#", "\\", "\\u0000", "\\uD800", "mesh = ", "source = ", "levels = []",
    "texture = []", "scale = 0.0", "rotate = { axis = [0.0, 0.0, 0.0], degrees = 1.0 }", "wrap = []",
    "source = { checkerboard = { size = 16384, rows = 1, cols = 1 } }", "source = {}", "quad", "cube", "quad.obj",
    "tex.png", "l1.png", "scene.toml", "../", "/", "1979-05-27T07:32:00Z", "true", "inf", "nan", "-0.0", "0x7f",
    "1e39", "[]", "[[]]", "{}", "\u{feff}", "\u{fffd}",
];

/// Values for a header field set to an extreme.
const FIELDS: &[u32] = &[
    0, 1, 2, 3, 4, 7, 8, 15, 16, 24, 32, 0x7f, 0x80, 0xff, 0x100, 0x7fff, 0x8000, 0xffff, 16384, 16385, 0x1_0000,
    0x7fff_ffff, 0x8000_0000, 0xffff_ffff, 0xffff_fffe,
];

/// Words that replace a word of OBJ text (file names, keywords, index forms).
const OBJ_WORDS: &[&str] = &[
    "m.mtl", "case.obj", "tex.png", "other\\ name.mtl", "missing.mtl", "../m.mtl", "/etc/passwd", ".", "..", "m.mtl/x",
    "red", "orange", "nope", "f", "v", "vt", "vn", "1/1/1", "1//1", "-1/-1/-1", "0/0/0", "1/99", "/", "//", "1/", "-9",
    "mtllib", "usemtl", "g", "o", "s", "l", "p", "curv", "\\",
];
/// Words that replace a word of MTL text.
const MTL_WORDS: &[&str] = &[
    "tex.png", "case.mtl", "case.obj", "missing.png", ".", "..", "../tex.png", "/etc/passwd", "tex.png/x", "C:\\tex.png",
    "newmtl", "Kd", "Ka", "map_Kd", "map_bump", "-s", "-o", "-t", "-clamp", "-mm", "-bm", "-texres", "-type", "on", "off",
    "maybe", "spectral", "xyz", "red", "orange", "-halo",
];
/// Contents that replace a quoted TOML string.
const TOML_WORDS: &[&str] = &[
    "quad", "cube", "sphere", "plane", "quad.obj", "quad.mtl", "tex.png", "l1.png", "l2.png", "scene.toml", "", ".", "..",
    "../quad.obj", "/etc/passwd", "quad.obj/", "missing.obj", "missing.png", "NEAREST", "LINEAR", "nearest",
    "NEAREST_MIPMAP_LINEAR", "LINEAR_MIPMAP_NEAREST", "linear_mipmap_linear", "CUBIC", "repeat", "clamp", "mirror",
    "Repeat", "srgb", "linear", "SRGB", "modulate", "decal", "add", "multiply", "\\u0000", "\u{e9}", "C:\\\\x",
];
/// Values that replace a TOML value (everything after `= ` on its line): every type, and
/// every shape the scene keys take, with bad numbers inside.
const TOML_VALUES: &[&str] = &[
    "1", "0", "-1", "0.0", "-0.0", "true", "\"x\"", "''", "[]", "[1.0]", "[1.0, 2.0]", "[1.0, 2.0, 3.0]",
    "[1.0, 2.0, 3.0, 4.0]", "[1, 2]", "{}", "{ axis = [0.0, 0.0, 0.0], degrees = 1.0 }",
    "{ axis = [0.0, 1.0, 0.0], degrees = nan }", "{ axis = [1.0, 0.0, 0.0] }", "nan", "inf", "-inf", "1e39",
    "[nan, 0.0, 0.0]", "[0.0, 0.0, 0.0]", "[inf, 1.0, 1.0]", "[16385, 1]", "[0, 0]", "[16384, 16384]",
    "[4294967296, 1]", "[-1, 1]", "4294967296", "{ checkerboard = { size = 0, rows = 0, cols = 0 } }",
    "{ checkerboard = { size = 16384, rows = 4294967295, cols = 1 } }", "{ color = [inf, 0.0, 0.0, 1.0] }",
    "{ checkerboard = { size = 4, rows = 1, cols = 1 }, color = [0.0, 0.0, 0.0, 0.0] }", "{ color = [1.0, 1.0] }",
    "[\"a\", \"b\", \"c\", \"d\"]", "[\"repeat\"]", "[\"repeat\", \"bogus\"]", "[\"tex.png\", \"tex.png\"]",
    "[{ checkerboard = { size = 1, rows = 1, cols = 1 } }]", "1979-05-27", "07:32:00", "[[]]", "[{}]",
    "{ mesh = \"quad\" }", "[{ mesh = \"cube\" }]", "0x10", "0o7", "0b1", "1_0", "+1.5e-3",
];

/// What a text kind's mutations know of its syntax.
struct Syntax {
    /// Inserted anywhere.
    tokens: &'static [&'static str],
    /// Replace a whitespace-separated word, or (TOML) a quoted string's contents.
    words: &'static [&'static str],
    /// TOML: strings are quoted and values follow `=`.
    toml: bool,
}

const OBJ_SYNTAX: Syntax = Syntax { tokens: OBJ_TOKENS, words: OBJ_WORDS, toml: false };
const MTL_SYNTAX: Syntax = Syntax { tokens: MTL_TOKENS, words: MTL_WORDS, toml: false };
const TOML_SYNTAX: Syntax = Syntax { tokens: TOML_TOKENS, words: TOML_WORDS, toml: true };

#[derive(Clone, Copy)]
enum Flavour {
    Text(&'static Syntax),
    Binary,
}

/// Byte ranges of number-like tokens: an optional sign, digits, '.', and an exponent.
fn numbers(data: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < data.len() {
        let starts = data[i].is_ascii_digit() || (matches!(data[i], b'-' | b'+' | b'.') && data.get(i + 1).is_some_and(u8::is_ascii_digit));
        if !starts || (i > 0 && (data[i - 1].is_ascii_alphanumeric() || data[i - 1] == b'.')) {
            i += 1;
            continue;
        }
        let s = i;
        i += 1;
        while i < data.len() && (data[i].is_ascii_digit() || matches!(data[i], b'.' | b'e' | b'E') || (matches!(data[i], b'-' | b'+') && matches!(data[i - 1], b'e' | b'E'))) {
            i += 1;
        }
        out.push((s, i));
    }
    out
}

/// Line boundaries (each range includes its newline).
fn lines(data: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, &b) in data.iter().enumerate() {
        if b == b'\n' {
            out.push((s, i + 1));
            s = i + 1;
        }
    }
    if s < data.len() {
        out.push((s, data.len()));
    }
    out
}

/// Ranges of whitespace-separated words, or (TOML) of quoted strings' contents.
fn words(data: &[u8], quoted: bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < data.len() {
        if quoted {
            if matches!(data[i], b'"' | b'\'') {
                let q = data[i];
                if let Some(n) = data[i + 1..].iter().position(|&b| b == q || b == b'\n') {
                    out.push((i + 1, i + 1 + n));
                    i += n + 2;
                    continue;
                }
            }
            i += 1;
        } else if data[i].is_ascii_whitespace() {
            i += 1;
        } else {
            let s = i;
            while i < data.len() && !data[i].is_ascii_whitespace() {
                i += 1;
            }
            out.push((s, i));
        }
    }
    out
}

/// Ranges of TOML values: after `= ` to the end of the line.
fn values(data: &[u8]) -> Vec<(usize, usize)> {
    lines(data)
        .into_iter()
        .filter_map(|(s, e)| {
            let line = &data[s..e];
            let eq = line.iter().position(|&b| b == b'=')?;
            let end = if line.last() == Some(&b'\n') { e - 1 } else { e };
            let start = s + eq + 1 + line[eq + 1..].iter().take_while(|&&b| b == b' ').count();
            (start <= end).then_some((start, end))
        })
        .collect()
}

fn random_range(rng: &mut Rng, len: usize, max: usize) -> (usize, usize) {
    let s = rng.below(len + 1);
    let n = rng.below(max.min(len - s) + 1);
    (s, s + n)
}

/// One mutation of `data`; `others` are the kind's seeds, for splicing.
fn mutate_once(rng: &mut Rng, data: &mut Vec<u8>, others: &[Vec<u8>], flavour: Flavour) {
    let len = data.len();
    // Text: often a mutation that keeps the syntax, so more cases get past the parser.
    if let Flavour::Text(syntax) = flavour {
        // TOML rejects almost any stray byte, so it gets the most of these.
        if rng.below(4) < if syntax.toml { 3 } else { 2 } {
            let (ranges, with): (Vec<(usize, usize)>, &[&str]) = match rng.below(if syntax.toml { 3 } else { 2 }) {
                0 => (numbers(data), NUMBERS),
                1 => (words(data, syntax.toml), syntax.words),
                _ => (values(data), TOML_VALUES),
            };
            if !ranges.is_empty() {
                let (s, e) = *rng.pick(&ranges);
                data.splice(s..e, rng.pick(with).bytes());
            }
            return;
        }
    }
    match rng.below(13) {
        // Flip a bit.
        0 if len > 0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        // Set a byte to a random or interesting value.
        1 if len > 0 => {
            let i = rng.below(len);
            data[i] = match rng.below(3) {
                0 => rng.next() as u8,
                1 => *rng.pick(&[0u8, 0xff, 0x7f, 0x80, b'\n', b'\r', b' ', b'/', b'\\', b'-', b'#', b'"', b'=', b'.', b'[', b']']),
                _ => *rng.pick(b"0123456789eE+-."),
            };
        }
        // Insert random bytes.
        2 => {
            let at = rng.below(len + 1);
            let n = 1 + rng.below(8);
            let bytes: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            data.splice(at..at, bytes);
        }
        // Delete a range.
        3 if len > 0 => {
            let (s, e) = random_range(rng, len, 16);
            data.drain(s..e);
        }
        // Duplicate a range in place (repeats statements, or header chunks).
        4 if len > 0 => {
            let (s, e) = random_range(rng, len, 64);
            let chunk = data[s..e].to_vec();
            let at = rng.below(data.len() + 1);
            data.splice(at..at, chunk);
        }
        // Splice: a prefix of this input and a suffix of another seed.
        5 => {
            let other = rng.pick(others);
            let cut = rng.below(len + 1);
            let from = rng.below(other.len() + 1);
            data.truncate(cut);
            data.extend_from_slice(&other[from..]);
        }
        // Truncate.
        6 if len > 0 => {
            let at = rng.below(len);
            data.truncate(at);
        }
        _ if matches!(flavour, Flavour::Binary) => mutate_binary(rng, data),
        // Duplicate a line.
        7 | 8 => {
            let l = lines(data);
            if !l.is_empty() {
                let (s, e) = *rng.pick(&l);
                let line = data[s..e].to_vec();
                let at = rng.pick(&l).0;
                data.splice(at..at, line);
            }
        }
        // Drop a line.
        9 => {
            let l = lines(data);
            if !l.is_empty() {
                let (s, e) = *rng.pick(&l);
                data.drain(s..e);
            }
        }
        // Insert a line of another seed.
        10 => {
            let other = rng.pick(others);
            let ol = lines(other);
            if !ol.is_empty() {
                let (s, e) = *rng.pick(&ol);
                let mut line = other[s..e].to_vec();
                if line.last() != Some(&b'\n') {
                    line.push(b'\n');
                }
                let starts: Vec<usize> = lines(data).iter().map(|r| r.0).collect();
                let at = if starts.is_empty() { data.len() } else { *rng.pick(&starts) };
                data.splice(at..at, line);
            }
        }
        // Replace a number.
        11 => {
            let n = numbers(data);
            if !n.is_empty() {
                let (s, e) = *rng.pick(&n);
                data.splice(s..e, rng.pick(NUMBERS).bytes());
            }
        }
        // Insert a token of the kind's syntax.
        _ => {
            if let Flavour::Text(syntax) = flavour {
                let at = rng.below(len + 1);
                data.splice(at..at, rng.pick(syntax.tokens).bytes());
            }
        }
    }
}

/// Header-field mutations: a u8, u16 or u32 (either byte order) in the first 64 bytes.
fn mutate_binary(rng: &mut Rng, data: &mut [u8]) {
    let width = *rng.pick(&[1usize, 2, 2, 4, 4]);
    let span = data.len().min(64);
    if span < width {
        return;
    }
    let at = rng.below(span - width + 1);
    let v = if rng.chance(4) { rng.next() as u32 } else { *rng.pick(FIELDS) };
    let bytes = if rng.chance(2) { v.to_le_bytes() } else { v.to_be_bytes() };
    let bytes = if rng.chance(2) || width == 4 { bytes } else { (v as u16 as u32).to_le_bytes() };
    match width {
        1 => data[at] = v as u8,
        2 => data[at..at + 2].copy_from_slice(&bytes[..2]),
        _ => data[at..at + 4].copy_from_slice(&bytes),
    }
}

/// A mutated copy of a seed: usually 1-3 mutations, sometimes many.
fn mutated(rng: &mut Rng, seeds: &[Vec<u8>], flavour: Flavour) -> (usize, Vec<u8>) {
    let which = rng.below(seeds.len());
    let mut data = seeds[which].clone();
    let count = if rng.chance(8) { 4 + rng.below(12) } else { 1 + rng.below(3) };
    for _ in 0..count {
        mutate_once(rng, &mut data, seeds, flavour);
    }
    (which, data)
}

// ---------------------------------------------------------------------------------------------
// PNG chunks' CRCs, so header mutations get past the CRC check and into the decoder.

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

fn fix_png_crcs(data: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= data.len() {
        let n = u32::from_be_bytes(data[at..at + 4].try_into().unwrap()) as usize;
        let Some(end) = (at + 8).checked_add(n).filter(|&e| e + 4 <= data.len()) else { return };
        let crc = crc32(&data[at + 4..end]);
        data[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
}

// ---------------------------------------------------------------------------------------------
// Running cases.

/// Classifies the library's results of one kind.
struct Checker {
    /// File names a case's error may name: the mutated file and the files beside it.
    names: Vec<String>,
    ok: usize,
    errors: usize,
    /// Which file each error named (by file name), for the summary.
    named: BTreeMap<String, usize>,
    /// Error messages (their start, digits as `#`), for ASHLAR_MUTATION_VERBOSE=1.
    messages: BTreeMap<String, usize>,
}

struct Run {
    kind: &'static str,
    dir: tempfile::TempDir,
    check: Checker,
    cases: usize,
    failures: Vec<String>,
    slowest: Vec<(Duration, usize)>,
}

impl Run {
    fn new(kind: &'static str, companions: &[(&str, Vec<u8>)]) -> Run {
        let dir = tempfile::tempdir().expect("a temporary folder");
        for (name, bytes) in companions {
            std::fs::write(dir.path().join(name), bytes).unwrap();
        }
        let names = companions.iter().map(|c| c.0.to_string()).collect();
        let check = Checker { names, ok: 0, errors: 0, named: BTreeMap::new(), messages: BTreeMap::new() };
        Run { kind, dir, check, cases: 0, failures: Vec::new(), slowest: Vec::new() }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// Runs `f` for case `case` (whose mutated input is `input`, written as `file`), catching
    /// panics and checking the error.
    fn call(&mut self, case: usize, file: &str, input: &[u8], what: &str, f: impl FnOnce(&mut Checker) -> Result<(), String>) {
        // The test's own checks return Err(String); the library's results go through `Checker`.
        let check = &mut self.check;
        match catch_unwind(AssertUnwindSafe(|| f(check))) {
            Ok(Ok(())) => {}
            Ok(Err(why)) => self.fail(case, file, input, &format!("{what}: {why}")),
            Err(payload) => {
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "(non-string panic payload)".into());
                self.fail(case, file, input, &format!("{what} panicked: {msg}"));
            }
        }
    }

    fn fail(&mut self, case: usize, file: &str, input: &[u8], why: &str) {
        let dir = target_dir().join("mutation-failures");
        let _ = std::fs::create_dir_all(&dir);
        let saved = dir.join(format!("{}-{case}-{file}", self.kind));
        let _ = std::fs::write(&saved, input);
        self.failures.push(format!("{} case {case} ({}): {why}", self.kind, saved.display()));
    }

    fn timed(&mut self, case: usize, start: Instant) {
        self.cases += 1;
        self.slowest.push((start.elapsed(), case));
        self.slowest.sort_by(|a, b| b.cmp(a));
        self.slowest.truncate(3);
    }

    fn finish(self, start: Instant) {
        let slow: Vec<String> = self.slowest.iter().map(|(d, c)| format!("case {c} {:.1} ms", d.as_secs_f64() * 1e3)).collect();
        eprintln!(
            "mutation {}: {} cases in {:.2} s (library calls: {} ok, {} typed errors; errors named {:?}; slowest {})",
            self.kind,
            self.cases,
            start.elapsed().as_secs_f64(),
            self.check.ok,
            self.check.errors,
            self.check.named,
            slow.join(", ")
        );
        if std::env::var_os("ASHLAR_MUTATION_VERBOSE").is_some() {
            let mut m: Vec<(&String, &usize)> = self.check.messages.iter().collect();
            m.sort_by(|a, b| b.1.cmp(a.1));
            for (msg, n) in m.iter().take(25) {
                eprintln!("  {} {n:6}  {msg}", self.kind);
            }
        }
        assert!(
            self.failures.is_empty(),
            "{} of {} {} cases failed:\n{}",
            self.failures.len(),
            self.cases,
            self.kind,
            self.failures.iter().take(20).cloned().collect::<Vec<_>>().join("\n")
        );
    }
}

impl Checker {
    /// Checks a library result: success, or an error that is non-empty and names a case file.
    fn outcome<T>(&mut self, r: Result<T, AssetError>) -> Result<Option<T>, String> {
        match r {
            Ok(v) => {
                self.ok += 1;
                Ok(Some(v))
            }
            Err(e) => {
                self.errors += 1;
                let text = e.to_string();
                if text.trim().is_empty() || e.message.trim().is_empty() {
                    return Err(format!("empty error text: {text:?}"));
                }
                // The file the error is about, by name (`path` is what its text starts with).
                let file = e.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let named = if self.names.contains(&file) && text.contains(&file) {
                    file
                } else {
                    return Err(format!("the error names no file of the case: {text}"));
                };
                *self.named.entry(named).or_default() += 1;
                let mut key: String = e.message.chars().take(40).map(|c| if c.is_ascii_digit() { '#' } else { c }).collect();
                key.truncate(key.trim_end().len());
                *self.messages.entry(key).or_default() += 1;
                Ok(None)
            }
        }
    }
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
}

fn cases(default: usize) -> usize {
    std::env::var("ASHLAR_MUTATION_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn text_seeds(seeds: &[&str]) -> Vec<Vec<u8>> {
    seeds.iter().map(|s| s.as_bytes().to_vec()).collect()
}

/// The first cases are the unmutated seeds, which must load.
fn input(rng: &mut Rng, case: usize, seeds: &[Vec<u8>], flavour: Flavour) -> (Vec<u8>, bool) {
    if case < seeds.len() {
        (seeds[case].clone(), true)
    } else {
        (mutated(rng, seeds, flavour).1, false)
    }
}

fn seed_must_load(is_seed: bool, ok: bool, what: &str) -> Result<(), String> {
    match is_seed && !ok {
        true => Err(format!("the unmutated seed does not load ({what})")),
        false => Ok(()),
    }
}

/// The mesh's arrays agree with each other: indices, ranges and materials in bounds.
fn check_mesh(m: &Mesh) -> Result<(), String> {
    let n = m.positions.len();
    if m.normals.len() != n || m.texcoords.as_ref().is_some_and(|t| t.len() != n) {
        return Err("normals or texcoords do not match positions".into());
    }
    if let Some(i) = m.indices.iter().find(|&&i| i as usize >= n) {
        return Err(format!("index {i} out of range of {n} positions"));
    }
    if !m.indices.len().is_multiple_of(3) {
        return Err("indices are not triangles".into());
    }
    for r in &m.ranges {
        if (r.first + r.count) as usize > m.indices.len() || r.material >= m.materials.len().max(1) {
            return Err(format!("draw range {}+{} (material {}) out of bounds", r.first, r.count, r.material));
        }
    }
    Ok(())
}

fn obj_and_json(run: &mut Checker, path: &Path, is_seed: bool) -> Result<bool, String> {
    let model = run.outcome(obj::load(path, &ObjOptions::default()))?;
    seed_must_load(is_seed, model.is_some(), "obj::load")?;
    if let Some(model) = &model {
        let json = ashlar_tools::obj2json::convert(model, false, true);
        serde_json::from_str::<serde_json::Value>(&json).map_err(|e| format!("obj2json wrote invalid JSON ({e})"))?;
        let _ = ashlar_tools::obj2json::convert(model, true, false);
    }
    Ok(model.is_some())
}

#[test]
fn mutated_obj_files() {
    let start = Instant::now();
    let seeds = text_seeds(OBJ_SEEDS);
    let mut run = Run::new("obj", &[("case.obj", Vec::new()), ("m.mtl", MTL_BASE.into()), ("tex.png", png_bytes(4, 4))]);
    let path = run.path("case.obj");
    for case in 0..cases(OBJ_CASES) {
        let t = Instant::now();
        let mut rng = Rng::for_case(1, case);
        let (data, is_seed) = input(&mut rng, case, &seeds, Flavour::Text(&OBJ_SYNTAX));
        std::fs::write(&path, &data).unwrap();
        run.call(case, "case.obj", &data, "obj::load / obj2json / load_mesh", |r| {
            obj_and_json(r, &path, is_seed)?;
            if let Some(mesh) = r.outcome(ashlar::model::load_mesh(&path, &ObjOptions::default()))? {
                check_mesh(&mesh)?;
            }
            Ok(())
        });
        run.timed(case, t);
    }
    run.finish(start);
}

#[test]
fn mutated_mtl_files() {
    let start = Instant::now();
    let seeds = text_seeds(MTL_SEEDS);
    let mut run = Run::new("mtl", &[("case.mtl", Vec::new()), ("case.obj", MTL_OBJ.into()), ("tex.png", png_bytes(4, 4))]);
    let (obj_path, mtl_path) = (run.path("case.obj"), run.path("case.mtl"));
    for case in 0..cases(MTL_CASES) {
        let t = Instant::now();
        let mut rng = Rng::for_case(2, case);
        let (data, is_seed) = input(&mut rng, case, &seeds, Flavour::Text(&MTL_SYNTAX));
        std::fs::write(&mtl_path, &data).unwrap();
        run.call(case, "case.mtl", &data, "obj::load / obj2json / Scene::load", |r| {
            obj_and_json(r, &obj_path, is_seed)?;
            // The MTL's maps become texture units, decoded here.
            let scene = r.outcome(ashlar::Scene::load(&obj_path))?;
            seed_must_load(is_seed, scene.is_some(), "Scene::load")?;
            Ok(())
        });
        run.timed(case, t);
    }
    run.finish(start);
}

#[test]
fn mutated_scene_files() {
    let start = Instant::now();
    let seeds = text_seeds(SCENE_SEEDS);
    let mut run = Run::new(
        "scene",
        &[
            ("scene.toml", Vec::new()),
            ("quad.obj", SCENE_OBJ.into()),
            ("quad.mtl", SCENE_MTL.into()),
            ("tex.png", png_bytes(4, 4)),
            ("l1.png", png_bytes(2, 2)),
            ("l2.png", png_bytes(1, 1)),
        ],
    );
    let path = run.path("scene.toml");
    for case in 0..cases(SCENE_CASES) {
        let t = Instant::now();
        let mut rng = Rng::for_case(3, case);
        let (data, is_seed) = input(&mut rng, case, &seeds, Flavour::Text(&TOML_SYNTAX));
        std::fs::write(&path, &data).unwrap();
        run.call(case, "scene.toml", &data, "Scene::load", |r| {
            let scene = r.outcome(ashlar::Scene::load(&path))?;
            seed_must_load(is_seed, scene.is_some(), "Scene::load")?;
            if let Some(s) = scene {
                for o in &s.objects {
                    check_mesh(&o.mesh)?;
                }
            }
            Ok(())
        });
        run.timed(case, t);
    }
    run.finish(start);
}

#[test]
fn mutated_image_headers() {
    let start = Instant::now();
    let seeds = image_seeds();
    let bytes: Vec<Vec<u8>> = seeds.iter().map(|s| s.1.clone()).collect();
    let exts: Vec<&str> = seeds.iter().map(|s| s.0).collect();
    let names: Vec<(String, Vec<u8>)> = ["png", "gif", "bmp", "tga", "jpg", "hdr"].iter().map(|e| (format!("case.{e}"), Vec::new())).collect();
    let companions: Vec<(&str, Vec<u8>)> = names.iter().map(|(n, b)| (n.as_str(), b.clone())).collect();
    let mut run = Run::new("image", &companions);
    for case in 0..cases(IMAGE_CASES) {
        let t = Instant::now();
        let mut rng = Rng::for_case(4, case);
        let (which, data, is_seed) = if case < bytes.len() {
            (case, bytes[case].clone(), true)
        } else {
            let (which, mut data) = mutated(&mut rng, &bytes, Flavour::Binary);
            if exts[which] == "png" && !rng.chance(4) {
                fix_png_crcs(&mut data);
            }
            (which, data, false)
        };
        // Usually the seed's own extension; sometimes another (TGA has no magic number).
        let ext = if !is_seed && rng.chance(8) { *rng.pick(&exts) } else { exts[which] };
        let file = format!("case.{ext}");
        let path = run.path(&file);
        std::fs::write(&path, &data).unwrap();
        run.call(case, &file, &data, "image::load", |r| {
            let img = r.outcome(ashlar::asset::image::load(&path, 16384))?;
            seed_must_load(is_seed, img.is_some(), "image::load")?;
            if let Some(img) = img {
                let texels = match &img.texels {
                    ashlar::asset::image::Texels::Rgba8(t) => t.len(),
                    ashlar::asset::image::Texels::Rgba32F(t) => t.len(),
                };
                if texels != img.width as usize * img.height as usize * 4 || img.width > 16384 || img.height > 16384 {
                    return Err(format!("{}x{} image with {texels} texel values", img.width, img.height));
                }
            }
            Ok(())
        });
        run.timed(case, t);
    }
    run.finish(start);
}
