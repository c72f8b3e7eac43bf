//! Adaptive displacement's fallback: a scene asking for `subdivide = "adaptive"` on a device
//! (or SPIR-V build) without tessellation is drawn from CPU-subdivided meshes instead, with a
//! warning that says how many levels stood in for it.

use std::borrow::Cow;

use crate::model::displacement::fallback_levels;
use crate::model::{subdivide, Scene, Subdivision};
use crate::Result;

use super::upload::source_size;

/// `scene` as it can be drawn: unchanged when tessellation is available or nothing asks for
/// it; otherwise a copy whose adaptive objects are subdivided (each once, for its densest
/// displacement texture) and whose displacements say so.
pub fn resolve(scene: &Scene, tessellation: Result<(), String>) -> Result<Cow<'_, Scene>> {
    let adaptive = |o: &crate::model::Object| {
        o.mesh.texcoords.is_some() && o.mesh.materials.iter().any(|m| m.displacement.as_ref().is_some_and(|d| d.subdivide == Subdivision::Adaptive))
    };
    let Err(why) = tessellation else { return Ok(Cow::Borrowed(scene)) };
    if !scene.objects.iter().any(adaptive) {
        return Ok(Cow::Borrowed(scene));
    }
    let mut scene = scene.clone();
    for o in scene.objects.iter_mut().filter(|o| adaptive(o)) {
        let size = o.mesh.materials.iter().filter_map(|m| m.displacement.as_ref()).map(|d| source_size(&d.texture.source)).max().unwrap_or(1);
        let levels = fallback_levels(&o.mesh, size);
        log::warn!("`{}`: adaptive displacement needs tessellation, which {why}; subdividing {levels} times on the CPU instead", o.name);
        o.mesh = subdivide(&o.mesh, levels).map_err(|source| super::RenderError::Subdivide { object: o.name.clone(), source })?;
        for m in &mut o.mesh.materials {
            if let Some(d) = &mut m.displacement {
                d.subdivide = Subdivision::Levels(levels);
            }
        }
    }
    Ok(Cow::Owned(scene))
}
