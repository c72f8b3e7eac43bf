//! `ashlar noise` as a script meets it: raw f32 that is model::noise's fractal sum at the
//! stated positions, images of the right shape, the 1D plot, far origins that keep their
//! fraction, and bad input that exits 2 naming the parameter and leaves no file.

use crate::common;

use std::path::Path;
use std::process::Output;

use ashlar::model::noise::{Interp, Noise};
use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `ashlar noise` with `args` and asserts it succeeded.
fn noise(dir: &Path, args: &[&str]) {
    let mut all = vec!["noise"];
    all.extend_from_slice(args);
    let o = ashlar(dir, &all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
}

fn read_f32(path: &Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes.len() % 4, 0);
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

/// One grid case: the CLI's arguments and the same request for the library.
struct Case {
    noise: Noise,
    size: [u32; 3],
    origin: [f64; 3],
    scale: f64,
}

impl Case {
    fn args(&self) -> Vec<String> {
        let n = &self.noise;
        let size = self.size[..n.dims as usize].iter().map(u32::to_string).collect::<Vec<_>>().join("x");
        let interp = format!("{:?}", n.interp).to_lowercase();
        let origin = self.origin.map(|o| o.to_string()).join(",");
        [
            ("--dims", n.dims.to_string()),
            ("--size", size),
            ("--period", n.period.to_string()),
            ("--octaves", n.octaves.to_string()),
            ("--interp", interp),
            ("--seed", n.seed.to_string()),
            ("--lacunarity", n.lacunarity.to_string()),
            ("--gain", n.gain.to_string()),
            ("--origin", origin),
            ("--scale", self.scale.to_string()),
        ]
        .into_iter()
        .flat_map(|(k, v)| [k.to_string(), v])
        .collect()
    }

    fn run(&self, dir: &Path, out: &str, extra: &[&str]) -> Vec<f32> {
        let args = self.args();
        let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
        all.extend_from_slice(extra);
        all.extend_from_slice(&["-o", out]);
        noise(dir, &all);
        read_f32(&dir.join(out))
    }

    /// The library's value at sample (i, j, k), taken at (i, j, k) · scale + origin.
    fn expected(&self, i: u32, j: u32, k: u32) -> f64 {
        let p = [i, j, k].map(|v| v as f64 * self.scale);
        self.noise.fractal([p[0] + self.origin[0], p[1] + self.origin[1], p[2] + self.origin[2]])
    }
}

#[test]
fn f32_output_is_the_fractal_sum_at_the_stated_positions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        Case { noise: Noise { octaves: 4, seed: 9, ..Noise::new(3, 8, Interp::Quintic) }, size: [7, 5, 3], origin: [1.5, -2.25, 0.75], scale: 0.37 },
        Case { noise: Noise { octaves: 6, seed: 2, gain: 0.6, ..Noise::new(2, 16, Interp::Cosine) }, size: [13, 9, 1], origin: [3.0, 40.5, 0.0], scale: 0.91 },
        Case { noise: Noise { octaves: 3, seed: 5, lacunarity: 3.0, ..Noise::new(1, 5, Interp::Linear) }, size: [50, 1, 1], origin: [-7.1, 0.0, 0.0], scale: 0.13 },
        // A fractional lacunarity: not periodic, so the origin is used as given.
        Case { noise: Noise { octaves: 5, seed: 1, lacunarity: 1.9, ..Noise::new(2, 8, Interp::Smoothstep) }, size: [6, 6, 1], origin: [9.3, -4.4, 0.0], scale: 0.5 },
    ];
    for (c, case) in cases.iter().enumerate() {
        let values = case.run(d, &format!("case{c}.f32"), &[]);
        let [w, h, depth] = case.size;
        assert_eq!(values.len(), (w * h * depth) as usize, "case {c}: W·H·D·4 bytes");
        let mut worst = 0.0f64;
        for k in 0..depth {
            for j in 0..h {
                for i in 0..w {
                    let got = values[(i + w * (j + h * k)) as usize] as f64;
                    worst = worst.max((got - case.expected(i, j, k)).abs());
                }
            }
        }
        // f32 rounding of a value in [0, 1] is at most 6e-8.
        assert!(worst < 1e-6, "case {c}: worst difference {worst}");
        assert!(values.iter().all(|v| (0.0..=1.0).contains(v)), "case {c}: values in [0, 1]");
    }
    // The default scale is period / W: one period across the width.
    let case = Case { noise: Noise { octaves: 2, ..Noise::new(2, 4, Interp::Smoothstep) }, size: [8, 3, 1], origin: [0.0; 3], scale: 0.5 };
    let explicit = case.run(d, "explicit.f32", &[]);
    noise(d, &["--dims", "2", "--size", "8x3", "--period", "4", "--octaves", "2", "--interp", "smoothstep", "-o", "default.f32"]);
    assert_eq!(read_f32(&d.join("default.f32")), explicit);
}

#[test]
fn far_origins_give_the_noise_of_their_remainder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = Noise { octaves: 8, seed: 4, ..Noise::new(3, 7, Interp::Quintic) };
    let far = [1_000_000_000i64, -999_999_999, 123_456_789];
    let frac = [0.375, -0.5, 0.125];
    let at = |axes: [i64; 3]| [0, 1, 2].map(|a| axes[a] as f64 + frac[a]);
    // The remainders by integer arithmetic, independently of the CLI's f64 reduction.
    let near = far.map(|a| a.rem_euclid(7));
    let far_case = Case { noise: base, size: [9, 7, 3], origin: at(far), scale: 0.3 };
    let near_case = Case { origin: at(near), ..far_case };
    let (f, n) = (far_case.run(d, "far.f32", &[]), near_case.run(d, "near.f32", &[]));
    assert_eq!(f.len(), n.len());
    let worst = f.iter().zip(&n).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "origin 1e9 vs its remainder: worst {worst}");
    // A naive f64 sum at 1e9 + i·scale would have lost nothing here either, so compare with
    // the library's near values too: the far output is the noise, not just self-consistent.
    let lib = near_case.expected(4, 3, 2) as f32;
    assert!((f[(4 + 9 * (3 + 7 * 2)) as usize] - lib).abs() < 1e-5);
    // 1D, with origin given as one number.
    let one = Case { noise: Noise { dims: 1, ..base }, size: [64, 1, 1], origin: [1e9 + 0.25, 0.0, 0.0], scale: 0.05 };
    let one_near = Case { origin: [(1_000_000_000i64.rem_euclid(7)) as f64 + 0.25, 0.0, 0.0], ..one };
    let (a, b) = (one.run(d, "far1.f32", &[]), one_near.run(d, "near1.f32", &[]));
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-5), "1D at 1e9");
}

#[test]
fn gpu_output_matches_the_cpu_at_near_and_far_origins() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let noise = Noise { octaves: 6, seed: 12, ..Noise::new(3, 8, Interp::Quintic) };
    for origin in [[0.5, -1.25, 3.0], [1e9 + 0.375, -1e9 + 0.5, 123_456_789.125]] {
        let case = Case { noise, size: [16, 8, 4], origin, scale: 0.37 };
        let (cpu, gpu) = (case.run(d, "cpu.f32", &[]), case.run(d, "gpu.f32", &["--gpu"]));
        assert_eq!(cpu.len(), gpu.len());
        let worst = cpu.iter().zip(&gpu).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(worst < 1e-6, "--gpu at {origin:?}: worst {worst}");
    }
    // The plot's octave terms are CPU-only, and --gpu says so rather than ignore it.
    let o = ashlar(d, &["noise", "--dims", "1", "--size", "64", "--period", "8", "--octaves", "2", "--interp", "linear", "--gpu", "-o", "plot.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--gpu"), "{}", stderr(&o));
    assert!(!d.join("plot.png").exists());
}

#[test]
fn images_decode_with_the_right_shape_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let case = Case { noise: Noise { octaves: 3, seed: 8, ..Noise::new(3, 8, Interp::Smoothstep) }, size: [12, 5, 4], origin: [0.5, 0.25, 1.0], scale: 0.4 };
    let raw = case.run(d, "n.f32", &[]);
    let run_as = |out: &str, format: &str| {
        let args = case.args();
        let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
        all.extend_from_slice(&["--format", format, "-o", out]);
        noise(d, &all);
        image::open(d.join(out)).unwrap()
    };
    // 3D slices are stacked vertically: W×(H·D), in the f32 order.
    let png = run_as("n.png", "png");
    assert_eq!((png.width(), png.height()), (12, 20));
    let grey = png.as_luma8().expect("8-bit grey");
    for (p, v) in grey.pixels().zip(&raw) {
        assert!((p.0[0] as f32 - v * 255.0).abs() <= 0.5 + 1e-3, "8-bit quantisation");
    }
    let png16 = run_as("n16.png", "png16");
    assert_eq!((png16.width(), png16.height()), (12, 20));
    let grey16 = png16.as_luma16().expect("16-bit grey");
    for (p, v) in grey16.pixels().zip(&raw) {
        assert!((p.0[0] as f32 - v * 65535.0).abs() <= 0.5 + 1e-2, "16-bit quantisation");
    }
    let exr = run_as("n.exr", "exr");
    assert_eq!((exr.width(), exr.height()), (12, 20));
    let rgb = exr.to_rgb32f();
    for (p, v) in rgb.pixels().zip(&raw) {
        assert_eq!(p.0, [*v; 3], "EXR holds the f32 values exactly, grey in R = G = B");
    }
    // 2D: W×H.
    noise(d, &["--dims", "2", "--size", "33x17", "--period", "16", "--octaves", "5", "--interp", "quintic", "-o", "2d.png"]);
    assert_eq!(image::image_dimensions(d.join("2d.png")).unwrap(), (33, 17));
    // 1D as png16 is a W×1 image, not the plot.
    noise(d, &["--dims", "1", "--size", "40", "--period", "8", "--octaves", "2", "--interp", "linear", "--format", "png16", "-o", "1d.png"]);
    assert_eq!(image::image_dimensions(d.join("1d.png")).unwrap(), (40, 1));
}

#[test]
fn dims_1_png_is_the_plot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    noise(d, &["--dims", "1", "--size", "300", "--period", "8", "--octaves", "5", "--interp", "smoothstep", "--seed", "1", "-o", "plot.png"]);
    let bytes = std::fs::read(d.join("plot.png")).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let img = image::load_from_memory(&bytes).unwrap();
    assert_eq!((img.width(), img.height()), (1024, 512), "the plot's size does not follow W");
    // Something was drawn: not a blank canvas.
    let rgb = img.to_rgb8();
    assert!(rgb.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 5_000);
}

#[test]
fn bad_input_exits_2_naming_the_parameter_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = ["--dims", "2", "--size", "16x16", "--period", "8", "--octaves", "3", "--interp", "linear"];
    // Each case replaces (or adds) one flag of `good`.
    let cases: &[(&str, &str, &str)] = &[
        ("--period", "0", "period"),
        ("--period", "65537", "period"),
        ("--octaves", "0", "octaves"),
        ("--octaves", "33", "octaves"),
        ("--dims", "4", "--dims"),
        ("--dims", "3", "--size"),
        ("--dims", "1", "--size"),
        ("--size", "0x16", "--size"),
        ("--size", "16x", "--size"),
        ("--size", "16x16x16", "--size"),
        ("--size", "16384x16384", "--size"),
        ("--interp", "cubic", "--interp"),
        ("--format", "tiff", "--format"),
        ("--origin", "nan,0,0", "--origin"),
        ("--origin", "0,inf,0", "--origin"),
        ("--origin", "1,2,3,4", "--origin"),
        ("--scale", "NaN", "--scale"),
        ("--scale", "inf", "--scale"),
        ("--scale", "1e308", "--scale"),
        ("--lacunarity", "nan", "lacunarity"),
        ("--lacunarity", "0", "lacunarity"),
        ("--lacunarity", "1e200", "lacunarity"),
        ("--gain", "inf", "gain"),
        ("--gain", "-0.5", "gain"),
    ];
    for (flag, value, names) in cases {
        let mut args = vec!["noise"];
        let mut replaced = false;
        for pair in good.chunks(2) {
            args.push(pair[0]);
            args.push(if pair[0] == *flag { replaced = true; value } else { pair[1] });
        }
        if !replaced {
            args.extend_from_slice(&[flag, value]);
        }
        args.extend_from_slice(&["-o", "out.f32"]);
        let o = ashlar(d, &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(names), "{flag} {value}: the message must name {names}: {err}");
        let left: Vec<_> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(left.is_empty(), "{flag} {value}: left {left:?}");
    }
    // The 4096³ bound and the memory cap each say which.
    let mut args = vec!["noise", "--dims", "3", "--size", "5000x5000x5000", "--period", "8", "--octaves", "1", "--interp", "linear", "-o", "big.f32"];
    let o = ashlar(d, &args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("4096^3"), "{}", stderr(&o));
    args[4] = "1024x1024x256";
    let o = ashlar(d, &args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--size") && stderr(&o).contains("cap"), "{}", stderr(&o));
    // An extension that names no format, without --format.
    let o = ashlar(d, &["noise", "--dims", "2", "--size", "4x4", "--period", "4", "--octaves", "1", "--interp", "linear", "-o", "out.tiff"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--format"), "{}", stderr(&o));
    // A 1D plot of more samples than it can show.
    let o = ashlar(d, &["noise", "--dims", "1", "--size", "100000", "--period", "4", "--octaves", "1", "--interp", "linear", "-o", "plot.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--size"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "left {left:?}");
}

/// A grid of more samples than one streamed band (4M) is written band by band (issue 22 §2:
/// memory stays a band whatever the size) with exactly the values the library computes whole,
/// band seams included; the 8-bit PNG agrees sample for sample.
#[test]
fn a_grid_larger_than_a_band_streams_the_same_values() {
    let d = tempfile::tempdir().unwrap();
    let (w, h) = (2053u32, 2111u32);
    let size = format!("{w}x{h}");
    let args = ["--dims", "2", "--size", &size, "--period", "16", "--octaves", "2", "--interp", "quintic", "--scale", "0.01"];
    noise(d.path(), &[&args[..], &["-o", "n.f32"]].concat());
    noise(d.path(), &[&args[..], &["-o", "n.png"]].concat());
    let want = ashlar::render::noise_on_cpu(&Noise { octaves: 2, ..Noise::new(2, 16, Interp::Quintic) }, [w, h, 1], [0.0; 3], 0.01).unwrap();
    let got = read_f32(&d.path().join("n.f32"));
    assert_eq!(got.len(), want.len());
    assert!(got.len() > 1 << 22, "more than one band");
    if let Some(i) = got.iter().zip(&want).position(|(a, b)| a.to_bits() != b.to_bits()) {
        panic!("sample {i} (row {}): streamed {} vs {}", i / w as usize, got[i], want[i]);
    }
    let png = image::open(d.path().join("n.png")).unwrap().into_luma8();
    assert_eq!(png.dimensions(), (w, h));
    assert!(png.pixels().zip(&want).all(|(p, v)| p.0[0] == (v.clamp(0.0, 1.0) * 255.0).round() as u8));
    // EXR is written as its encoder asks for pixels, a band computed at a time.
    noise(d.path(), &[&args[..], &["-o", "n.exr"]].concat());
    let exr = image::open(d.path().join("n.exr")).unwrap().into_rgb32f();
    assert_eq!(exr.dimensions(), (w, h));
    assert!(exr.pixels().zip(&want).all(|(p, v)| p.0.iter().all(|c| c.to_bits() == v.to_bits())), "EXR holds the f32 values in R, G and B");
}

/// `--gpu` streams too: bands of rows through one band-sized buffer, with exactly the bits of
/// the whole grid in one dispatch, band seams included.
#[test]
fn the_gpu_streams_a_grid_larger_than_a_band_with_the_same_bits() {
    let d = tempfile::tempdir().unwrap();
    let (w, h) = (1031u32, 4099u32);
    let size = format!("{w}x{h}");
    let args = ["--dims", "2", "--size", &size, "--period", "16", "--octaves", "3", "--interp", "smoothstep", "--scale", "0.013", "--origin", "1e9,-7.25", "--gpu"];
    noise(d.path(), &[&args[..], &["-o", "g.f32"]].concat());
    let ctx = common::context(None);
    let noise = Noise { octaves: 3, ..Noise::new(2, 16, Interp::Smoothstep) };
    let want = ashlar::render::noise_on_gpu(&ctx, &noise, [w, h, 1], [1e9, -7.25, 0.0], 0.013).unwrap();
    let got = read_f32(&d.path().join("g.f32"));
    assert_eq!(got.len(), want.len());
    assert!(got.len() > 1 << 22, "more than one band");
    if let Some(i) = got.iter().zip(&want).position(|(a, b)| a.to_bits() != b.to_bits()) {
        panic!("sample {i} (row {}): streamed {} vs whole {}", i / w as usize, got[i], want[i]);
    }
}
