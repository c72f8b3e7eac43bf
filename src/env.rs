//! The environment variables ashlar's tools read, in one place outside `gpu/`: the CLI and
//! tests call [`ContextOptions::from_env`]; the library itself never reads the environment.

use std::path::PathBuf;

use crate::gpu::{ContextOptions, ShaderCompiler, Validation};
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

impl ContextOptions {
    /// Options from the environment, as the CLI uses them:
    ///
    /// | variable | option |
    /// | --- | --- |
    /// | `ASHLAR_DEVICE` | `device` |
    /// | `ASHLAR_VALIDATION=1` | `validation`: if installed |
    /// | `ASHLAR_REQUIRE_VALIDATION=1` | `validation`: required |
    /// | `ASHLAR_SHADER_COMPILER` | `shader_compiler` (`glslang` or `naga`) |
    /// | `ASHLAR_CACHE_DIR` | `pipeline_cache` ([`pipeline_cache_dir`]) |
    pub fn from_env() -> Result<Self> {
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
        Ok(Self {
            device: std::env::var("ASHLAR_DEVICE").ok().filter(|s| !s.trim().is_empty()),
            validation,
            shader_compiler,
            pipeline_cache: pipeline_cache_dir(),
        })
    }
}
