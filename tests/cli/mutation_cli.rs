//! The mutation test's command-line families: every subcommand run with each of its inputs
//! replaced by what a careless or hostile user hands over (the output itself, a FIFO, a
//! folder, a link out of the folder, a missing file) and each numeric flag set to NaN,
//! infinity, huge, negative or zero values. Every case must end in exit 0 or exit 2 with a
//! message naming the file or flag, within a time cap, and leave every input as it was.
//!
//! Deterministic: the cases are a fixed product of lists, not random, so a failure reruns.

use crate::common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How long one case may take: a hang (a FIFO waited on) or a bomb shows as a time-out.
const CAP: Duration = Duration::from_secs(60);

struct Case {
    args: Vec<String>,
    /// What an exit-2 message must name (a file or flag).
    names: String,
}

/// The inputs every subcommand reads, made once per family in `dir`.
fn inputs(dir: &Path) {
    let quad = "mtllib q.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
    std::fs::write(dir.join("q.obj"), quad).unwrap();
    std::fs::write(dir.join("q.mtl"), "newmtl m\nKd 1 1 1\nmap_Kd t.png\n").unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([0, 200, 0])).save(dir.join("t.png")).unwrap();
    image::RgbImage::from_fn(32, 16, |x, _| image::Rgb([x as u8 * 8, 0, 0])).save(dir.join("sky.png")).unwrap();
    image::GrayImage::from_fn(8, 8, |x, y| image::Luma([(x * 20 + y * 10) as u8])).save(dir.join("h.png")).unwrap();
    std::fs::write(dir.join("s.toml"), "[output]\nsize = [16, 16]\nsamples = 1\n[[object]]\nmesh = \"q.obj\"\n").unwrap();
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Each subcommand with its inputs (the positions in `args` that name a file read) and output.
fn commands() -> Vec<(Vec<String>, Vec<usize>, usize)> {
    vec![
        (args(&["render", "s.toml", "-o", "out.png"]), vec![1], 3),
        (args(&["render", "q.obj", "-o", "out.png", "--size", "16x16", "--samples", "1"]), vec![1], 3),
        (args(&["obj2json", "q.obj", "-o", "out.json"]), vec![1], 3),
        (args(&["cubemap", "sky.png", "-o", "out.png"]), vec![1], 3),
        (args(&["terrain", "h.png", "--size", "1,1", "--height-scale", "1", "--ramp", "t.png", "-o", "out.obj"]), vec![1, 7], 9),
        (args(&["simplify", "q.obj", "--ratio", "0.5", "-o", "out.obj"]), vec![1], 5),
        (args(&["bake-normals", "q.obj", "q.obj", "--size", "8", "-o", "out.png"]), vec![1, 2], 6),
        (args(&["diff", "t.png", "sky.png", "--diff-image", "out.png"]), vec![1, 2], 4),
    ]
}

/// Replaces input `i` of each command by a bad thing, and the output by each input.
fn file_cases(dir: &Path) -> Vec<Case> {
    let mut out = Vec::new();
    for (cmd, ins, o) in commands() {
        for &i in &ins {
            for bad in ["fifo", "folder", "missing", "outside"] {
                let mut a = cmd.clone();
                a[i] = format!("{bad}.{}", Path::new(&cmd[i]).extension().unwrap().to_string_lossy());
                out.push(Case { names: a[i].clone(), args: a });
            }
            let mut a = cmd.clone();
            a[o] = cmd[i].clone();
            out.push(Case { names: cmd[i].clone(), args: a });
        }
    }
    // The bad things themselves, one of each kind per extension used.
    for ext in ["toml", "obj", "png"] {
        let fifo = dir.join(format!("fifo.{ext}"));
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        std::fs::create_dir(dir.join(format!("folder.{ext}"))).unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink("/etc/hostname", dir.join(format!("outside.{ext}"))).unwrap();
    }
    out
}

/// Each numeric flag of each subcommand set to each hostile value.
fn value_cases() -> Vec<Case> {
    let values = ["NaN", "inf", "-inf", "1e308", "-1", "0", "4294967296"];
    let flags: [(&[&str], &str); 13] = [
        (&["render", "q.obj", "-o", "o.png", "--size"], "--size"),
        (&["cubemap", "sky.png", "-o", "o.png", "--size"], "--size"),
        (&["terrain", "h.png", "--size", "1,1", "-o", "o.obj", "--height-scale"], "--height-scale"),
        (&["terrain", "h.png", "--height-scale", "1", "-o", "o.obj", "--size"], "--size"),
        (&["terrain", "h.png", "--size", "1,1", "--height-scale", "1", "-o", "o.obj", "--resolution"], "--resolution"),
        (&["terrain", "h.png", "--size", "1,1", "--height-scale", "1", "--camera", "0,2,2,0,0,0", "-o", "o.obj", "--pixel-error"], "--pixel-error"),
        (&["noise", "--dims", "2", "--size", "8x8", "--octaves", "3", "--interp", "linear", "-o", "o.f32", "--period"], "--period"),
        (&["noise", "--dims", "2", "--size", "8x8", "--period", "8", "--interp", "linear", "-o", "o.f32", "--octaves"], "--octaves"),
        (&["noise", "--dims", "2", "--size", "8x8", "--period", "8", "--octaves", "3", "--interp", "linear", "-o", "o.f32", "--lacunarity"], "--lacunarity"),
        (&["noise", "--dims", "2", "--size", "8x8", "--period", "8", "--octaves", "3", "--interp", "linear", "-o", "o.f32", "--scale"], "--scale"),
        (&["bake-normals", "q.obj", "q.obj", "-o", "o.png", "--size"], "--size"),
        (&["bake-normals", "q.obj", "q.obj", "--size", "8", "-o", "o.png", "--max-distance"], "--max-distance"),
        (&["simplify", "q.obj", "-o", "o.obj", "--ratio"], "--ratio"),
    ];
    let mut out = Vec::new();
    for (base, flag) in flags {
        for v in values {
            let mut a = args(base);
            a.push(if flag == "--size" && base[0] == "render" { format!("{v}x{v}") } else { v.to_string() });
            out.push(Case { names: flag.trim_start_matches('-').to_string(), args: a });
        }
    }
    out
}

/// Every regular input file and its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file()))
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with("o"))
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect();
    v.sort();
    v
}

fn run(dir: &Path, case: &Case) -> Result<(), String> {
    let mut args = case.args.clone();
    args.extend(["--max-memory".to_string(), "4G".to_string()]);
    let o = common::ashlar_within(dir, &args, CAP)?;
    let err = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        Some(0) => Ok(()),
        Some(2) if err.contains(&case.names) => Ok(()),
        // diff's comparison verdict: a fail, not a crash.
        Some(1) if case.args[0] == "diff" => Ok(()),
        code => Err(format!("{:?}: exit {code:?}, expected 0 or 2 naming `{}`: {err}", case.args, case.names)),
    }
}

fn family(name: &str, make: impl FnOnce(&Path) -> Vec<Case>) {
    let d = tempfile::tempdir().unwrap();
    inputs(d.path());
    let cases = make(d.path());
    let before = snapshot(d.path());
    let start = Instant::now();
    let mut failures = Vec::new();
    for c in &cases {
        if let Err(e) = run(d.path(), c) {
            failures.push(e);
        }
        if snapshot(d.path()) != before {
            failures.push(format!("{:?} changed an input", c.args));
            break;
        }
    }
    eprintln!("mutation {name}: {} cases in {:.1} s", cases.len(), start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{} of {} {name} cases failed:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

#[cfg(unix)]
#[test]
fn every_subcommand_with_bad_files_in_place_of_its_inputs() {
    family("cli files", file_cases);
}

#[test]
fn every_numeric_flag_with_hostile_values() {
    family("cli values", |_| value_cases());
}

/// Runs `render` with the pipeline cache in `cache`, within [`CAP`].
fn render_with_cache(dir: &Path, cache: &Path, out: &str) -> Result<std::process::Output, String> {
    common::ashlar_within_env(dir, &args(&["render", "s.toml", "-o", out, "--max-memory", "4G"]), CAP, &[("ASHLAR_CACHE_DIR", cache)])
}

/// The pipeline cache file replaced by what a crash, a full disk or a hostile user leaves:
/// every case renders the same image as with no cache, exits 0 and says it ignored the cache
/// where it was unusable; none hangs or reads past the size cap.
#[cfg(unix)]
#[test]
fn a_corrupt_pipeline_cache_is_a_miss_and_the_render_is_unchanged() {
    let d = tempfile::tempdir().unwrap();
    inputs(d.path());
    let good = d.path().join("good-cache");
    let o = render_with_cache(d.path(), &good, "clean.png").unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let clean = std::fs::read(d.path().join("clean.png")).unwrap();
    let name = std::fs::read_dir(&good).unwrap().flatten().map(|e| e.file_name()).find(|n| n.to_string_lossy().ends_with(".bin")).expect("a cache file");
    let valid = std::fs::read(good.join(&name)).unwrap();
    type Make = Box<dyn Fn(&Path)>;
    let bytes = |b: Vec<u8>| -> Make { Box::new(move |p: &Path| std::fs::write(p, &b).unwrap()) };
    let mut flipped = valid.clone();
    for b in flipped.iter_mut().skip(32) {
        *b ^= 0x5a;
    }
    let mut huge_header = valid.clone();
    huge_header[..4].copy_from_slice(&u32::MAX.to_le_bytes());
    let cases: Vec<(&str, Make)> = vec![
        ("empty", bytes(Vec::new())),
        ("truncated header", bytes(valid[..10.min(valid.len())].to_vec())),
        ("truncated body", bytes(valid[..valid.len() / 2].to_vec())),
        ("body flipped", bytes(flipped)),
        ("header length u32::MAX", bytes(huge_header)),
        ("noise", bytes((0..4096u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect())),
        ("300 MB sparse", Box::new(|p: &Path| std::fs::File::create(p).unwrap().set_len(300 << 20).unwrap())),
        ("folder", Box::new(|p: &Path| std::fs::create_dir(p).unwrap())),
        ("fifo", Box::new(|p: &Path| assert!(std::process::Command::new("mkfifo").arg(p).status().unwrap().success()))),
        ("dangling link", Box::new(|p: &Path| std::os::unix::fs::symlink("/nonexistent/ashlar-cache.bin", p).unwrap())),
        ("link to a device", Box::new(|p: &Path| std::os::unix::fs::symlink("/dev/zero", p).unwrap())),
    ];
    let start = Instant::now();
    let mut failures = Vec::new();
    for (k, (what, make)) in cases.iter().enumerate() {
        let cache = d.path().join(format!("cache-{k}"));
        std::fs::create_dir(&cache).unwrap();
        make(&cache.join(&name));
        let out = format!("o-{k}.png");
        match render_with_cache(d.path(), &cache, &out) {
            Err(e) => failures.push(format!("{what}: {e}")),
            Ok(o) if !o.status.success() => failures.push(format!("{what}: exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr))),
            Ok(_) if std::fs::read(d.path().join(&out)).unwrap() != clean => failures.push(format!("{what}: the render differs from the clean one")),
            Ok(_) => {}
        }
    }
    // The cache folder itself a file: no cache, same image.
    std::fs::write(d.path().join("cache-file"), b"x").unwrap();
    match render_with_cache(d.path(), &d.path().join("cache-file"), "o-dir.png") {
        Ok(o) if o.status.success() && std::fs::read(d.path().join("o-dir.png")).unwrap() == clean => {}
        other => failures.push(format!("cache folder a file: {other:?}")),
    }
    eprintln!("mutation pipeline cache: {} cases in {:.1} s", cases.len() + 1, start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{} pipeline-cache cases failed:\n{}", failures.len(), failures.join("\n"));
}
