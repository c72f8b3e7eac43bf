//! Bounds, as a hostile user tests them: every size a file or flag asks for is multiplied out
//! and checked against the memory budget or the device's limits before anything is
//! allocated (exit 2 naming the parameter, the figure and the limit; never an abort), values
//! that would make NaN or infinity are refused, and scene errors name the file and line.

use crate::common;

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use common::ashlar;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit 2, quickly, with a message that contains every one of `names`.
fn refused(o: &Output, names: &[&str]) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    for n in names {
        assert!(stderr(o).contains(n), "the message names {n}: {}", stderr(o));
    }
}

fn timed(dir: &Path, args: &[&str]) -> (Output, Duration) {
    let t = Instant::now();
    let o = ashlar(dir, args);
    (o, t.elapsed())
}

#[test]
fn sizes_past_the_memory_budget_exit_2_before_allocating() {
    let d = tempfile::tempdir().unwrap();
    image::GrayImage::from_fn(2, 2, |x, y| image::Luma([(x * 100 + y * 50) as u8])).save(d.path().join("h.png")).unwrap();
    image::RgbImage::from_pixel(64, 32, image::Rgb([90, 120, 200])).save(d.path().join("sky.png")).unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    std::fs::write(d.path().join("t.obj"), obj).unwrap();
    let cases: [(&[&str], &[&str]); 6] = [
        (&["cubemap", "test-pattern:16384", "-o", "x.png"], &["test-pattern:16384", "memory budget"]),
        (&["cubemap", "test-pattern:1024", "-o", "x.png", "--max-memory", "64M"], &["test-pattern:1024", "64.0 MiB", "--max-memory"]),
        (&["cubemap", "sky.png", "--size", "8192", "-o", "x.png", "--max-memory", "1G"], &["--size 8192", "1.0 GiB"]),
        (&["terrain", "h.png", "--size", "1,1", "--height-scale", "1", "--resolution", "8193", "-o", "t8.obj", "--max-memory", "1G"], &["--resolution 8193", "vertices"]),
        (&["bake-normals", "t.obj", "t.obj", "--size", "16384", "-o", "n.png", "--max-memory", "512M"], &["--size 16384", "texels"]),
        // Noise streams a band of rows at a time: only a budget below one band refuses it.
        (&["noise", "--dims", "2", "--size", "11585x11585", "--period", "8", "--octaves", "2", "--interp", "linear", "-o", "n.exr", "--max-memory", "16M"], &["--size 11585x11585", "samples a band"]),
    ];
    for (args, names) in cases {
        let (o, t) = timed(d.path(), args);
        refused(&o, names);
        assert!(t < Duration::from_secs(20), "{args:?} took {t:?}: refused before the work, not after");
    }
    // The environment variable sets the budget too, and a size within it runs.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .args(["cubemap", "test-pattern:512", "-o", "x.png"])
        .current_dir(d.path())
        .env("ASHLAR_MAX_MEMORY", "16M")
        .env("LP_NUM_THREADS", "2")
        .output()
        .unwrap();
    refused(&o, &["ASHLAR_MAX_MEMORY", "16.0 MiB"]);
    let o = ashlar(d.path(), &["cubemap", "test-pattern:64", "-o", "x.png", "--max-memory", "1G"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_dir(d.path()).unwrap().flatten().all(|e| !e.file_name().to_string_lossy().ends_with(".tmp")));
}

#[test]
fn scene_sizes_past_the_budget_name_the_file_and_line() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("env.toml"), "[output]\nsize = [8, 8]\n[environment]\nsource = { test_pattern = 16384 }\nskybox = true\n").unwrap();
    refused(&ashlar(d.path(), &["render", "env.toml", "-o", "o.png", "--max-memory", "1G"]), &["env.toml:4", "test_pattern", "16384", "memory budget"]);
    std::fs::write(d.path().join("ter.toml"), "[output]\nsize = [8, 8]\n[[object]]\nmesh = { terrain = { height = { noise = { period = 4 } }, size = [1.0, 1.0], height_scale = 1.0, resolution = 8193 } }\n").unwrap();
    refused(&ashlar(d.path(), &["render", "ter.toml", "-o", "o.png", "--max-memory", "1G"]), &["ter.toml:4", "resolution", "8193"]);
}

#[test]
fn images_past_the_devices_limits_are_refused_before_they_are_made() {
    let d = tempfile::tempdir().unwrap();
    image::RgbImage::from_pixel(64, 32, image::Rgb([90, 120, 200])).save(d.path().join("sky.png")).unwrap();
    // The budget allows it; lavapipe's maxResourceSize does not: refused by name, with no
    // validation message (the harness fails on any) and no out-of-memory.
    let o = ashlar(d.path(), &["cubemap", "sky.png", "--size", "16384", "-o", "x.png", "--max-memory", "1T"]);
    refused(&o, &["16384"]);
    assert!(stderr(&o).contains("maxResourceSize") || stderr(&o).contains("exceeds this device"), "{}", stderr(&o));
    assert!(!d.path().join("x.png").exists());
}

#[test]
fn noise_that_would_overflow_is_refused_never_written_as_nan() {
    let d = tempfile::tempdir().unwrap();
    let base = ["noise", "--dims", "2", "--size", "8x8", "--period", "16", "--interp", "smoothstep", "-o", "n.f32"];
    let o = ashlar(d.path(), &[&base[..], &["--octaves", "3", "--lacunarity", "1e154"]].concat());
    refused(&o, &["lacunarity", "e154"]);
    assert!(!stderr(&o).contains("000000000000"), "numbers in e-notation, not 155 digits: {}", stderr(&o));
    assert!(!d.path().join("n.f32").exists());
    // A fractional lacunarity far from the origin: the reach is what overflows.
    let o = ashlar(d.path(), &[&base[..], &["--octaves", "32", "--lacunarity", "1e10", "--origin", "1e300,0,0"]].concat());
    refused(&o, &["lacunarity"]);
    // The same noise as a scene terrain is refused at its line.
    std::fs::write(
        d.path().join("t.toml"),
        "[output]\nsize = [8, 8]\n[[object]]\nmesh = { terrain = { height = { noise = { period = 16, octaves = 3, lacunarity = 1e154, interp = \"smoothstep\" } }, size = [1.0, 1.0], height_scale = 1.0 } }\n",
    )
    .unwrap();
    refused(&ashlar(d.path(), &["render", "t.toml", "-o", "o.png"]), &["t.toml:4", "lacunarity"]);
    // Within range, every value is finite.
    let o = ashlar(d.path(), &[&base[..], &["--octaves", "8", "--lacunarity", "2"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(d.path().join("n.f32")).unwrap();
    assert!(bytes.chunks(4).all(|c| f32::from_le_bytes(c.try_into().unwrap()).is_finite()));
}

#[test]
fn terrain_refuses_heights_that_scale_past_f32() {
    let d = tempfile::tempdir().unwrap();
    image::Rgb32FImage::from_fn(4, 4, |x, _| image::Rgb([if x == 2 { 3e38 } else { 1.0 }; 3])).save(d.path().join("h.exr")).unwrap();
    let o = ashlar(d.path(), &["terrain", "h.exr", "--size", "1,1", "--height-scale", "10", "-o", "t.obj"]);
    refused(&o, &["h.exr", "texel (2, 0)", "--height-scale"]);
    assert!(!d.path().join("t.obj").exists());
}

#[test]
fn light_counts_are_checked_when_the_scene_is_read_with_the_line() {
    let d = tempfile::tempdir().unwrap();
    let lights: String = (0..5).map(|_| "[[light]]\ndirection = [0.0, -1.0, 0.0]\n").collect();
    std::fs::write(d.path().join("l.toml"), format!("[[object]]\nmesh = \"cube\"\n{lights}")).unwrap();
    let o = ashlar(d.path(), &["render", "l.toml", "-o", "o.png"]);
    refused(&o, &["l.toml:12", "at most 4 lights"]);
}

#[test]
fn cubemap_tells_an_image_by_its_content_not_its_name() {
    let d = tempfile::tempdir().unwrap();
    let img = image::RgbImage::from_fn(64, 32, |x, y| image::Rgb([x as u8 * 4, y as u8 * 8, 128]));
    img.save_with_format(d.path().join("sky.png"), image::ImageFormat::Jpeg).unwrap();
    let o = ashlar(d.path(), &["cubemap", "sky.png", "-o", "x.png"]);
    assert!(o.status.success(), "a JPEG named .png converts: {}", stderr(&o));
}

/// A FIFO where the pipeline cache file should be is a miss with a warning, not a hang.
#[cfg(unix)]
#[test]
fn a_pipeline_cache_that_is_not_a_regular_file_is_a_miss() {
    let d = tempfile::tempdir().unwrap();
    let cache = d.path().join("cache");
    let run = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
            .args(["render", "-o", "o.png", "--size", "16x16"])
            .current_dir(d.path())
            .env("ASHLAR_CACHE_DIR", &cache)
            .env("LP_NUM_THREADS", "2")
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    assert!(run().wait().unwrap().success());
    let file = std::fs::read_dir(&cache).unwrap().flatten().map(|e| e.path()).find(|p| p.extension().is_some_and(|e| e == "bin")).expect("a cache file");
    std::fs::remove_file(&file).unwrap();
    assert!(std::process::Command::new("mkfifo").arg(&file).status().unwrap().success());
    let mut child = run();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(start.elapsed() < Duration::from_secs(60), "render hangs on a FIFO cache");
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("ignoring the pipeline cache"), "{}", stderr(&o));
}

#[test]
fn a_mistake_inside_a_table_names_the_field_and_the_variant_meant() {
    let d = tempfile::tempdir().unwrap();
    let cases = [
        ("mesh = { terrain = { heigth = \"h.png\", size = [1.0, 1.0], height_scale = 1.0 } }", &["t.toml:2", "terrain", "heigth"][..]),
        ("mesh = { terrain = { height = { noise = { perod = 4 } }, size = [1.0, 1.0], height_scale = 1.0 } }", &["t.toml:2", "noise", "perod"]),
        ("mesh = { terrain = { height = \"h.png\", size = [1.0, 1.0], height_scale = \"high\" } }", &["t.toml:2", "height_scale"]),
        ("mesh = \"quad\"\nrotate = { axes = [1.0, 0.0, 0.0], degrees = 90.0 }", &["t.toml:3", "axes", "axis"]),
        ("mesh = \"quad\"\n[[object.texture]]\nsource = { normal_bumps = { size = 64 } }", &["t.toml:4", "normal_bumps", "cells"]),
        ("mesh = \"quad\"\n[[object.texture]]\nsource = { checker = { size = 64 } }", &["t.toml:4", "checker", "checkerboard"]),
    ];
    for (object, names) in cases {
        std::fs::write(d.path().join("t.toml"), format!("[[object]]\n{object}\n")).unwrap();
        let o = ashlar(d.path(), &["render", "t.toml", "-o", "o.png"]);
        refused(&o, names);
        assert!(!stderr(&o).contains("did not match any variant"), "{}", stderr(&o));
    }
    // A tiny rotation axis is a direction, not zero.
    std::fs::write(d.path().join("t.toml"), "[output]\nsize = [8, 8]\n[[object]]\nmesh = \"quad\"\nrotate = { axis = [1e-30, 0.0, 0.0], degrees = 30.0 }\n").unwrap();
    let o = ashlar(d.path(), &["render", "t.toml", "-o", "o.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn warnings_read_like_errors_and_reports_name_things_one_way() {
    let d = tempfile::tempdir().unwrap();
    common::quad_obj(d.path(), "m");
    std::fs::write(d.path().join("q.mtl"), "newmtl m\nKd 1 1 1\nmade_up 1\nmade_up 2\nPr 0.5\n").unwrap();
    let o = ashlar(d.path(), &["render", "q.obj", "-o", "o.png", "--size", "16x16", "--report"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.matches("unknown MTL statement `made_up`").count(), 1, "warned once a file: {err}");
    assert!(err.contains("warning: q.mtl:3: unknown MTL statement"), "{err}");
    assert!(!err.contains("WARN") && !err.contains("Pr"), "{err}");
    // A skybox-only scene lists its pipelines without an empty first entry.
    std::fs::write(d.path().join("sky.toml"), "[output]\nsize = [8, 8]\n[environment]\nsource = { test_pattern = 8 }\nskybox = true\n").unwrap();
    let o = ashlar(d.path(), &["render", "sky.toml", "-o", "s.png", "--report"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("made pipelines: skybox\n"), "{}", stderr(&o));
    // --up takes an axis, and refuses anything else by name.
    assert!(ashlar(d.path(), &["render", "q.obj", "-o", "u.png", "--size", "16x16", "--up", "+Z"]).status.success());
    refused(&ashlar(d.path(), &["render", "q.obj", "-o", "u.png", "--up", "W"]), &["--up", "+Z"]);
}

#[test]
fn quoted_input_is_cut_not_echoed_whole() {
    let d = tempfile::tempdir().unwrap();
    let mut obj = b"v 1 2 x".to_vec();
    obj.extend(std::iter::repeat_n(b'9', 10_000_000));
    obj.extend_from_slice(b"\nf 1 1 1\n");
    std::fs::write(d.path().join("big.obj"), obj).unwrap();
    let o = ashlar(d.path(), &["obj2json", "big.obj", "-o", "o.json"]);
    refused(&o, &["big.obj:1", "bytes in all"]);
    assert!(o.stderr.len() < 400, "{} bytes of message", o.stderr.len());
}

/// The budget is the scene's: textures each within it cannot add up past it.
#[test]
fn a_scenes_textures_share_one_budget() {
    let d = tempfile::tempdir().unwrap();
    for (name, c) in [("a.png", 10u8), ("b.png", 200)] {
        image::RgbaImage::from_fn(256, 256, |x, y| image::Rgba([c, x as u8, y as u8, 255])).save(d.path().join(name)).unwrap();
    }
    let object = |tex: &str| format!("[[object]]\nmesh = \"quad\"\n[[object.texture]]\nsource = \"{tex}\"\n");
    std::fs::write(d.path().join("one.toml"), format!("[output]\nsize = [8, 8]\n{}", object("a.png"))).unwrap();
    std::fs::write(d.path().join("two.toml"), format!("[output]\nsize = [8, 8]\n{}{}", object("a.png"), object("b.png"))).unwrap();
    // 256² decodes with 2 MiB of transient room and keeps 256 KiB: one fits in 2200 KiB, two do not.
    let o = ashlar(d.path(), &["render", "one.toml", "-o", "one.png", "--max-memory", "2200K"]);
    assert!(o.status.success(), "{}", stderr(&o));
    refused(&ashlar(d.path(), &["render", "two.toml", "-o", "two.png", "--max-memory", "2200K"]), &["b.png", "left of the budget"]);
    // Procedural sources and environments are made at upload: the scene's sum of what it will
    // hold is checked before any upload. 1024² checkerboards cost 4 × 10/3 bytes a texel.
    let board = |n: u32| format!("[[object]]\nmesh = \"quad\"\n[[object.texture]]\nsource = {{ checkerboard = {{ size = {n}, rows = 4, cols = 4 }} }}\n");
    std::fs::write(d.path().join("boards.toml"), format!("[output]\nsize = [8, 8]\n{}{}", board(1024), board(1023))).unwrap();
    let o = ashlar(d.path(), &["render", "boards.toml", "-o", "b.png", "--max-memory", "32M"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ashlar(d.path(), &["render", "boards.toml", "-o", "b.png", "--max-memory", "20M"]);
    refused(&o, &["boards.toml", "once uploaded", "checkerboard 1024²", "checkerboard 1023²", "20.0 MiB"]);
    std::fs::write(d.path().join("sky.toml"), format!("[output]\nsize = [8, 8]\n[environment]\nsource = {{ test_pattern = 512 }}\n{}", board(1024))).unwrap();
    refused(&ashlar(d.path(), &["render", "sky.toml", "-o", "s.png", "--max-memory", "20M"]), &["sky.toml", "the environment", "checkerboard 1024²"]);
}

/// Peak host memory is about the output's size (issue 22 §2), measured by the kernel for each
/// child process, above a run of the same command at a tiny size (the process's own ~80 MB
/// with lavapipe). The output's bytes are its raw image: the cross's 4N × 3N RGBA8 for
/// `cubemap`, N² RGB8 for `bake-normals`.
/// - `cubemap`, 64×32 equirect to 2048² faces: on lavapipe the cube (half floats, the same
///   48 N² bytes as the cross) is host memory, and its readback holds it once more before the
///   image is freed; the cross is streamed row by row. Measured 1.96× (was 4.6×: every face
///   decoded to f32, the chain, the readback's copy and the cross).
/// - `bake-normals` at 4096²: the map is held as the 8-bit texels written, padded in place,
///   and streamed. Measured 0.97× (was 20×: f64 normals as `Option`s, copied by dilation).
/// - `noise` at 4096² to an 8-bit PNG: computed and written a 16 MB band of rows at a time.
///   Measured 1.3× (was 5.5×: the f32 grid, its pixels and the encoded file, all whole).
#[cfg(target_os = "linux")]
#[test]
fn peak_memory_stays_near_the_output() {
    let d = tempfile::tempdir().unwrap();
    image::RgbImage::from_fn(64, 32, |x, y| image::Rgb([(x * 4) as u8, (y * 8) as u8, 128])).save(d.path().join("eq.png")).unwrap();
    for f in ["sphere_smooth.obj", "textured_sphere_smooth.obj", "sphere_smooth.mtl", "textured_sphere_smooth.mtl"] {
        std::fs::copy(common::asset(&format!("meshes/{f}")), d.path().join(f)).unwrap();
    }
    let peak = |args: &[&str]| {
        let (code, err, bytes) = common::ashlar_peak(d.path(), args);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        bytes as f64
    };
    // The big run's peak above the tiny run's, over the output's bytes, at most `limit`.
    let within = |what: &str, (base, big): (f64, f64), output: f64, limit: f64| {
        let ratio = (big - base) / output;
        eprintln!("{what}: peak {:.0} MB, {:.0} MB above the tiny run: {ratio:.2}× the output", big / 1e6, (big - base) / 1e6);
        assert!(ratio < limit, "{what} peaks at {ratio:.2}× its output");
    };
    let cube = |n: u32| peak(&["cubemap", "eq.png", "--size", &n.to_string(), "-o", &format!("c{n}.png")]);
    within("cubemap 2048² from an equirect", (cube(16), cube(2048)), 48.0 * 2048.0 * 2048.0, 2.3);
    let bake = |n: u32| peak(&["bake-normals", "sphere_smooth.obj", "textured_sphere_smooth.obj", "--allow-overlap", "--size", &n.to_string(), "-o", &format!("n{n}.png")]);
    within("bake-normals 4096²", (bake(16), bake(4096)), 3.0 * 4096.0 * 4096.0, 1.5);
    let noise = |n: u32, out: &str, gpu: bool| {
        let size = format!("{n}x{n}");
        let mut args = vec!["noise", "--dims", "2", "--size", &size, "--period", "16", "--octaves", "2", "--interp", "quintic", "-o", out];
        args.extend(gpu.then_some("--gpu"));
        peak(&args)
    };
    within("noise 4096² PNG", (noise(16, "g16.png", false), noise(4096, "g.png", false)), 4096.0 * 4096.0, 2.0);
    // EXR (grey in RGB f32, 12 bytes a sample) is written as its encoder asks: one band held.
    within("noise 4096² EXR", (noise(16, "g16.exr", false), noise(4096, "g.exr", false)), 12.0 * 4096.0 * 4096.0, 0.5);
    // --gpu streams bands through one band-sized buffer.
    within("noise --gpu 4096² f32", (noise(16, "g16.f32", true), noise(4096, "g.f32", true)), 4.0 * 4096.0 * 4096.0, 1.0);
    // A cube from faces (here the test pattern) is held as its upload bytes, not in f32.
    let pattern = (peak(&["cubemap", "test-pattern:16", "-o", "t16.png"]), peak(&["cubemap", "test-pattern:2048", "-o", "t.png"]));
    within("cubemap test-pattern:2048", pattern, 48.0 * 2048.0 * 2048.0, 2.0);
    // An HDR cross (RGBA f32, 12 cells × 16 bytes a face texel) is written from the half floats read back.
    let o = common::ashlar(d.path(), &["noise", "--dims", "2", "--size", "64x32", "--period", "4", "--octaves", "2", "--interp", "quintic", "-o", "hdr.exr"]);
    assert!(o.status.success());
    let hdr = |n: u32| peak(&["cubemap", "hdr.exr", "--size", &n.to_string(), "-o", &format!("h{n}.exr")]);
    within("cubemap 2048² HDR cross out", (hdr(16), hdr(2048)), 192.0 * 2048.0 * 2048.0, 1.0);
    // That cross read back in: an EXR is decoded straight into the f32 texels kept.
    let cross_in = (peak(&["cubemap", "h16.exr", "-o", "x16.exr"]), peak(&["cubemap", "h2048.exr", "-o", "x2048.exr"]));
    within("cubemap from a 2048² HDR cross", cross_in, 192.0 * 2048.0 * 2048.0, 1.5);
}
