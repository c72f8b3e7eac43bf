//! `[environment]` and `[object.environment]`: the scene file's cube-map keys.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::{Ctx, MAX_SIZE};
use crate::asset::AssetError;
use crate::asset::AssetRoot;
use crate::model::environment::{EnvMode, Environment, EnvironmentSource, ObjectEnvironment};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EnvironmentTable {
    source: Spanned<EnvSourceSpec>,
    size: Option<Spanned<u32>>,
    skybox: Option<bool>,
    exposure: Option<Spanned<f32>>,
    rotate_y: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "environment `source` must be a file name, { faces = [six file names] }, { cross = \"file\" } or { test_pattern = size }"
)]
enum EnvSourceSpec {
    Path(String),
    Table(EnvSourceTable),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvSourceTable {
    faces: Option<Vec<String>>,
    cross: Option<String>,
    test_pattern: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectEnvTable {
    mode: Option<Spanned<String>>,
    ior: Option<Spanned<f32>>,
    mix: Option<Spanned<f32>>,
    glossy: Option<bool>,
    irradiance: Option<bool>,
}

impl Ctx<'_> {
    /// A file an environment names, through the same folder checks as textures.
    fn env_file(&self, root: &AssetRoot, dir: &Path, span: &std::ops::Range<usize>, name: &str) -> Result<PathBuf, AssetError> {
        let resolved = root.resolve(dir, name).or_else(|e| self.err(span.clone(), format!("environment `source`: {e}")))?;
        if let Some(why) = crate::asset::unreadable(&resolved) {
            return self.err(span.clone(), format!("environment file {} {why}", resolved.display()));
        }
        Ok(resolved)
    }

    pub(super) fn environment(&self, root: &AssetRoot, dir: &Path, t: &EnvironmentTable) -> Result<Environment, AssetError> {
        let span = t.source.span();
        let source = match t.source.get_ref() {
            EnvSourceSpec::Path(p) => EnvironmentSource::Equirect(self.env_file(root, dir, &span, p)?),
            EnvSourceSpec::Table(EnvSourceTable { faces: Some(f), cross: None, test_pattern: None }) => {
                if f.len() != 6 {
                    return self.err(span, format!("`faces` takes six files (+X, -X, +Y, -Y, +Z, -Z: px nx py ny pz nz), got {}", f.len()));
                }
                let paths = f.iter().map(|p| self.env_file(root, dir, &span, p)).collect::<Result<Vec<_>, _>>()?;
                EnvironmentSource::Faces(paths.try_into().expect("six faces"))
            }
            EnvSourceSpec::Table(EnvSourceTable { faces: None, cross: Some(c), test_pattern: None }) => {
                EnvironmentSource::Cross(self.env_file(root, dir, &span, c)?)
            }
            EnvSourceSpec::Table(EnvSourceTable { faces: None, cross: None, test_pattern: Some(n) }) => {
                if !(1..=MAX_SIZE).contains(n) {
                    return self.err(span, format!("`test_pattern` is a face size in 1..={MAX_SIZE}, got {n}"));
                }
                let faces = 6 * *n as u64 * *n as u64;
                if let Err(e) = root.budget.check(format!("`test_pattern` {n}"), &[(faces, "face texels"), (4, "bytes (RGBA8)")]) {
                    return self.err(span, e.to_string());
                }
                EnvironmentSource::TestPattern(*n)
            }
            EnvSourceSpec::Table(_) => return self.err(span, "environment `source` takes one of `faces`, `cross` or `test_pattern`"),
        };
        let mut env = Environment::new(source);
        if let Some(s) = &t.size {
            if !(1..=MAX_SIZE).contains(s.get_ref()) {
                return self.err(s.span(), format!("`size` must be a face size in 1..={MAX_SIZE}, got {}", s.get_ref()));
            }
            if !matches!(env.source, EnvironmentSource::Equirect(_)) {
                return self.err(s.span(), "`size` applies to an equirectangular source; faces, crosses and test patterns have their own");
            }
            env.size = Some(*s.get_ref());
        }
        if let Some(b) = t.skybox {
            env.skybox = b;
        }
        if let Some(e) = &t.exposure {
            if !e.get_ref().is_finite() {
                return self.err(e.span(), "`exposure` must be a finite number of stops");
            }
            env.exposure = *e.get_ref();
        }
        if let Some(r) = &t.rotate_y {
            if !r.get_ref().is_finite() {
                return self.err(r.span(), "`rotate_y` must be a finite number of degrees");
            }
            env.rotate_y = *r.get_ref();
        }
        Ok(env)
    }

    pub(super) fn object_environment(&self, t: &ObjectEnvTable) -> Result<ObjectEnvironment, AssetError> {
        let mut env = ObjectEnvironment::default();
        if let Some(m) = &t.mode {
            env.mode = m.get_ref().parse::<EnvMode>().or_else(|e| self.err(m.span(), e))?;
        }
        if let Some(i) = &t.ior {
            if !(i.get_ref().is_finite() && *i.get_ref() > 0.0) {
                return self.err(i.span(), format!("`ior` must be a positive number, got {}", i.get_ref()));
            }
            env.ior = *i.get_ref();
        }
        if let Some(m) = &t.mix {
            if !(0.0..=1.0).contains(m.get_ref()) {
                return self.err(m.span(), format!("`mix` must be in 0..=1, got {}", m.get_ref()));
            }
            env.mix = *m.get_ref();
        }
        if let Some(g) = t.glossy {
            env.glossy = g;
        }
        if let Some(i) = t.irradiance {
            env.irradiance = i;
        }
        Ok(env)
    }
}
