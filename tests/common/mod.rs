//! Shared test setup: lavapipe pinned to 2 threads, validation on, and golden-image checks.
#![allow(dead_code)]

pub mod bake;
pub mod envmaps;
pub mod golden;
pub mod normal_maps;

use std::path::PathBuf;
use std::sync::{Arc, Once};

use ashlar::gpu::{Context, ContextOptions, ShaderCompiler, Validation, ValidationStats};

static SETUP: Once = Once::new();

/// Must run before any Vulkan call in a test binary; every test calls it first.
pub fn setup() {
    SETUP.call_once(|| {
        // Lavapipe splits rasterisation across threads; pinning the count keeps results
        // independent of the machine's cores. Set before any thread reads the environment.
        std::env::set_var("LP_NUM_THREADS", "2");
        // For the ashlar binary the tests run; the library reads no environment.
        std::env::set_var("ASHLAR_VALIDATION", "1");
        std::env::set_var("ASHLAR_CACHE_DIR", target_dir().join("test-pipeline-cache"));
        let _ = env_logger::builder().is_test(true).try_init();
    });
}

/// The repository's root (the library's folder), from the library's tests or the CLI crate's.
pub fn manifest_dir() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.ancestors().find(|p| p.join("shaders").is_dir() && p.join("tests/golden").is_dir()).map(PathBuf::from).unwrap_or(here)
}

/// The `ashlar` binary: set for the CLI crate's tests, which alone run it.
fn binary() -> &'static str {
    option_env!("CARGO_BIN_EXE_ashlar").expect("the ashlar binary is run by the CLI crate's tests (tests/cli) only")
}

pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| manifest_dir().join("target"))
}

pub fn asset(rel: &str) -> PathBuf {
    manifest_dir().join("tests/assets").join(rel)
}

/// Runs the `ashlar` binary in `dir` with lavapipe pinned and the shared pipeline cache.
/// Validation is on (setup() exports ASHLAR_VALIDATION=1) and a render that saw any report
/// says so on stderr, which no successful test run may contain.
pub fn ashlar(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    setup();
    let o = std::process::Command::new(binary())
        .args(args)
        .current_dir(dir)
        .env("LP_NUM_THREADS", "2")
        .env("ASHLAR_CACHE_DIR", target_dir().join("test-pipeline-cache"))
        .output()
        .expect("run ashlar");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("validation layer reported"), "{err}");
    o
}

/// Runs the `ashlar` binary in `dir` as [`ashlar`] does, killing it if it has not finished
/// within `limit`: `Err` then, so a hang (a FIFO waited on) fails the test instead of stalling it.
pub fn ashlar_within(dir: &std::path::Path, args: &[String], limit: std::time::Duration) -> Result<std::process::Output, String> {
    ashlar_within_env(dir, args, limit, &[])
}

/// As [`ashlar_within`], with `env` set after the defaults (a test's own `ASHLAR_CACHE_DIR`).
pub fn ashlar_within_env(dir: &std::path::Path, args: &[String], limit: std::time::Duration, env: &[(&str, &std::path::Path)]) -> Result<std::process::Output, String> {
    setup();
    let mut command = std::process::Command::new(binary());
    command.args(args).current_dir(dir).env("LP_NUM_THREADS", "2").env("ASHLAR_CACHE_DIR", target_dir().join("test-pipeline-cache"));
    for (k, v) in env {
        command.env(k, v);
    }
    let mut child = command.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().expect("run ashlar");
    let start = std::time::Instant::now();
    while child.try_wait().expect("wait for ashlar").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("ashlar {args:?} still running after {limit:?}"));
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    Ok(child.wait_with_output().expect("ashlar's output"))
}

/// Runs the binary in `dir` to its end and returns its exit code, stderr and peak resident
/// memory in bytes: the kernel's `ru_maxrss` of that one child (`wait4`), not of the test.
#[cfg(target_os = "linux")]
pub fn ashlar_peak(dir: &std::path::Path, args: &[&str]) -> (Option<i32>, String, u64) {
    setup();
    let err = tempfile::NamedTempFile::new().unwrap();
    // Reaped by wait4 below, which std's wait cannot do (it discards the child's rusage).
    #[allow(clippy::zombie_processes)]
    let child = std::process::Command::new(binary())
        .args(args)
        .current_dir(dir)
        .env("LP_NUM_THREADS", "2")
        .env("ASHLAR_CACHE_DIR", target_dir().join("test-pipeline-cache"))
        .stdout(std::process::Stdio::null())
        .stderr(err.reopen().unwrap())
        .spawn()
        .expect("run ashlar");
    let (mut status, mut usage) = (0i32, std::mem::MaybeUninit::<libc::rusage>::zeroed());
    // SAFETY: the pid is this process's unwaited child; status and usage are valid for writes.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, usage.as_mut_ptr()) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4");
    // SAFETY: wait4 succeeded, so it filled `usage`.
    let usage = unsafe { usage.assume_init() };
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    (code, std::fs::read_to_string(err.path()).unwrap_or_default(), usage.ru_maxrss as u64 * 1024)
}

/// The options every test context uses: validation (required where the test script says
/// so), the shared pipeline cache, and `compiler` (None: glslang).
pub fn options(compiler: Option<ShaderCompiler>) -> ContextOptions {
    let required = std::env::var_os("ASHLAR_REQUIRE_VALIDATION").is_some();
    ContextOptions {
        device: None,
        validation: if required { Validation::Required } else { Validation::IfInstalled },
        shader_compiler: compiler.unwrap_or_default(),
        pipeline_cache: Some(target_dir().join("test-pipeline-cache")),
    }
}

/// A validated context; `compiler` None means the default (glslang).
pub fn context(compiler: Option<ShaderCompiler>) -> Context {
    setup();
    let ctx = Context::new(&options(compiler)).expect("a Vulkan 1.3 device (install mesa-vulkan-drivers for lavapipe)");
    if std::env::var_os("ASHLAR_REQUIRE_VALIDATION").is_some() {
        assert!(ctx.validation().layer_enabled(), "validation required but the layer is not enabled");
    } else if !ctx.validation().layer_enabled() {
        eprintln!("WARNING: VK_LAYER_KHRONOS_validation is not installed; validation counts are vacuous");
    }
    ctx
}

/// Whether the layer is on, for tests about the layer itself. Without it they cannot check
/// anything, so they say so loudly; CI sets ASHLAR_REQUIRE_VALIDATION, where that cannot happen.
pub fn layer_enabled(ctx: &Context, test: &str) -> bool {
    let on = ctx.validation().layer_enabled();
    if !on {
        assert!(std::env::var_os("ASHLAR_REQUIRE_VALIDATION").is_none());
        eprintln!("WARNING: validation layer missing; {test} checks nothing");
    }
    on
}

/// Drops the context (so destruction-time reports count too) and asserts no validation
/// error or warning was reported over its whole life.
pub fn finish(ctx: Context) {
    let stats: Arc<ValidationStats> = ctx.validation().clone();
    drop(ctx);
    assert_clean(&stats);
}

pub fn assert_clean(stats: &ValidationStats) {
    assert_eq!(
        stats.problems(),
        0,
        "validation reported {} error(s) and {} warning(s):\n{}",
        stats.errors(),
        stats.warnings(),
        stats.messages().join("\n")
    );
}

/// IEEE half to f32, for reading float render targets back (no crate needed for tests).
pub fn half(bits: u16) -> f32 {
    let (sign, exp, frac) = ((bits >> 15) as u32, ((bits >> 10) & 0x1f) as i32, (bits & 0x3ff) as f32);
    let mag = match exp {
        0 => frac / 1024.0 * 2f32.powi(-14),
        31 if frac == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        e => (1.0 + frac / 1024.0) * 2f32.powi(e - 15),
    };
    if sign == 1 { -mag } else { mag }
}

/// Deterministic, non-trivial texels (an LCG), opaque: `w`×`h` RGBA8.
pub fn noise(w: u32, h: u32, seed: u32) -> Vec<u8> {
    let mut x = seed.wrapping_mul(2654435761).wrapping_add(1);
    (0..w * h * 4)
        .map(|i| {
            x = x.wrapping_mul(1664525).wrapping_add(1013904223);
            if i % 4 == 3 { 255 } else { (x >> 24) as u8 }
        })
        .collect()
}

/// Writes `q.obj` into `dir`: a 2×2 quad facing +Z with UVs 0..1, using material `material`
/// from `q.mtl` (which the caller writes).
pub fn quad_obj(dir: &std::path::Path, material: &str) {
    let obj = format!("mtllib q.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl {material}\nf 1/1 2/2 3/3 4/4\n");
    std::fs::write(dir.join("q.obj"), obj).unwrap();
}
