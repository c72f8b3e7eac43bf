//! The environment variables the CLI reads, in one place outside the library: each command
//! calls [`context_options`]; the library itself never reads the environment.

use std::path::PathBuf;

use ashlar::asset::budget::{parse_bytes, MemoryBudget};
use ashlar::asset::Progress;
use ashlar::gpu::{ContextOptions, ShaderCompiler, Validation};
use crate::{Error, Result};

fn flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0")
}

/// `ASHLAR_CACHE_DIR`, else `$XDG_CACHE_HOME/ashlar`, else `~/.cache/ashlar`; `off`: none.
pub fn pipeline_cache_dir() -> Option<PathBuf> {
    match std::env::var_os("ASHLAR_CACHE_DIR") {
        Some(v) if v == "off" => None,
        Some(v) if !v.is_empty() => Some(PathBuf::from(v)),
        _ => std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("ashlar")),
    }
}

/// Context options from the environment, as the CLI uses them:
///
/// | variable | option |
/// | --- | --- |
/// | `ASHLAR_DEVICE` | `device` |
/// | `ASHLAR_VALIDATION=1` | `validation`: if installed |
/// | `ASHLAR_REQUIRE_VALIDATION=1` | `validation`: required |
/// | `ASHLAR_SHADER_COMPILER` | `shader_compiler` (`glslang` or `naga`) |
/// | `ASHLAR_CACHE_DIR` | `pipeline_cache` ([`pipeline_cache_dir`]) |
pub fn context_options() -> Result<ContextOptions> {
    let validation = if flag("ASHLAR_REQUIRE_VALIDATION") {
        Validation::Required
    } else if flag("ASHLAR_VALIDATION") {
        Validation::IfInstalled
    } else {
        Validation::Off
    };
    let shader_compiler = match std::env::var("ASHLAR_SHADER_COMPILER") {
        Ok(v) if !v.is_empty() => v.parse::<ShaderCompiler>().map_err(|e| Error::Usage(format!("ASHLAR_SHADER_COMPILER: {e}")))?,
        _ => ShaderCompiler::Glslang,
    };
    Ok(ContextOptions {
        device: std::env::var("ASHLAR_DEVICE").ok().filter(|s| !s.trim().is_empty()),
        validation,
        shader_compiler,
        pipeline_cache: pipeline_cache_dir(),
    })
}

/// The host memory budget for one command: `--max-memory` (`flag`), else `ASHLAR_MAX_MEMORY`,
/// else min(½ physical RAM, the cgroup's `memory.max`, `RLIMIT_AS`), since CI runners are
/// containers whose limit is not the machine's.
pub fn memory_budget(flag: Option<u64>) -> Result<MemoryBudget> {
    if let Some(b) = flag {
        return Ok(MemoryBudget::new(b, "--max-memory"));
    }
    if let Ok(v) = std::env::var("ASHLAR_MAX_MEMORY") {
        if !v.trim().is_empty() {
            let b = parse_bytes(&v).map_err(|e| Error::Usage(format!("ASHLAR_MAX_MEMORY: {e}")))?;
            return Ok(MemoryBudget::new(b, "ASHLAR_MAX_MEMORY"));
        }
    }
    let mut best = MemoryBudget::new(u64::MAX, "no limit found");
    let mut take = |b: Option<u64>, source: &'static str| {
        if let Some(b) = b.filter(|&b| b < best.bytes) {
            best = MemoryBudget::new(b, source);
        }
    };
    take(physical_ram().map(|r| r / 2), "half of physical RAM");
    take(cgroup_limit(), "the cgroup's memory.max");
    take(address_space_limit(), "RLIMIT_AS");
    Ok(best)
}

/// MemTotal from /proc/meminfo.
fn physical_ram() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// cgroup v2's memory.max (or v1's limit_in_bytes) of this process's own cgroup.
fn cgroup_limit() -> Option<u64> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let rel = own.lines().find_map(|l| l.strip_prefix("0::")).unwrap_or("/").trim();
    let v2 = PathBuf::from("/sys/fs/cgroup").join(rel.trim_start_matches('/')).join("memory.max");
    let read = |p: &std::path::Path| std::fs::read_to_string(p).ok().and_then(|s| s.trim().parse::<u64>().ok());
    read(&v2).or_else(|| read(std::path::Path::new("/sys/fs/cgroup/memory.max"))).or_else(|| read(std::path::Path::new("/sys/fs/cgroup/memory/memory.limit_in_bytes")))
}

fn address_space_limit() -> Option<u64> {
    #[cfg(unix)]
    {
        let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: getrlimit writes one rlimit into the struct it is given, which lives here.
        let ok = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut r) } == 0;
        (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(r.rlim_cur as u64)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// `--max-memory`, on every subcommand that allocates.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct MemoryArgs {
    /// Host memory budget, e.g. 2G or 512M [env: ASHLAR_MAX_MEMORY] [default: min(½ RAM,
    /// cgroup memory.max, RLIMIT_AS)]; sizes past it exit 2 before allocating
    #[arg(long, value_name = "SIZE", value_parser = parse_bytes)]
    pub max_memory: Option<u64>,
}

impl MemoryArgs {
    /// The budget these arguments and the environment give.
    pub fn budget(&self) -> Result<MemoryBudget> {
        memory_budget(self.max_memory)
    }
}

/// A [`Progress`] that draws an indicatif bar on stderr when it is a terminal and the work has
/// run for over a second (so quick steps never flash a bar); none otherwise.
pub fn terminal_progress() -> Progress {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return Progress::none();
    }
    let start = std::time::Instant::now();
    let bar = indicatif::ProgressBar::hidden();
    if let Ok(style) = indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len}, {eta} left") {
        bar.set_style(style);
    }
    let shown = std::sync::atomic::AtomicBool::new(false);
    Progress::new(move |what, done, total| {
        if !shown.load(std::sync::atomic::Ordering::Relaxed) && start.elapsed().as_secs_f32() > 1.0 {
            shown.store(true, std::sync::atomic::Ordering::Relaxed);
            bar.set_message(what.to_string());
            bar.set_length(total);
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        bar.set_position(done);
        if done >= total {
            bar.finish_and_clear();
        }
    })
}
