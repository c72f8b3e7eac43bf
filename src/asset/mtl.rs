//! Wavefront MTL files into CPU materials.

use std::collections::HashMap;
use std::path::Path;

/// The MTL values the renderer uses, as written in the file (`None` where a key is absent).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MtlMaterial {
    pub name: String,
    pub ka: Option<[f32; 3]>,
    pub kd: Option<[f32; 3]>,
    pub ks: Option<[f32; 3]>,
    pub ns: Option<f32>,
    pub ni: Option<f32>,
    pub d: Option<f32>,
    pub illum: Option<u8>,
    pub map_kd: Option<String>,
}

/// Rewrites what tobj cannot read into what it can: a one-value colour (`Kd 0.5`, which the
/// MTL spec allows) makes tobj panic, so it is expanded to three values first.
fn normalise(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        let rest: Vec<&str> = words.collect();
        if matches!(key, "Ka" | "Kd" | "Ks" | "Ke" | "Tf") && rest.len() == 1 {
            out.push_str(&format!("{key} {0} {0} {0}\n", rest[0]));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// Parses MTL text. `path` is only for messages.
pub fn parse(path: &Path, text: &str) -> Result<Vec<MtlMaterial>, String> {
    let normalised = normalise(text);
    let (materials, _) = tobj::load_mtl_buf(&mut normalised.as_bytes())
        .map_err(|e| format!("{}: invalid MTL: {e}", path.display()))?;
    Ok(materials.into_iter().map(from_tobj).collect())
}

pub(crate) fn from_tobj(m: tobj::Material) -> MtlMaterial {
    MtlMaterial {
        name: m.name,
        ka: m.ambient,
        kd: m.diffuse,
        ks: m.specular,
        ns: m.shininess,
        ni: m.optical_density,
        d: m.dissolve,
        illum: m.illumination_model,
        map_kd: m.diffuse_texture,
    }
}

/// Name → index, for `usemtl` lookups.
pub fn index(materials: &[MtlMaterial]) -> HashMap<&str, usize> {
    materials.iter().enumerate().map(|(i, m)| (m.name.as_str(), i)).collect()
}

/// The other way, to hand our parse back to tobj's OBJ loader.
pub(crate) fn to_tobj(m: MtlMaterial) -> tobj::Material {
    tobj::Material {
        name: m.name,
        ambient: m.ka,
        diffuse: m.kd,
        specular: m.ks,
        shininess: m.ns,
        optical_density: m.ni,
        dissolve: m.d,
        illumination_model: m.illum,
        diffuse_texture: m.map_kd,
        ..Default::default()
    }
}
