//! An object's vertex streams, in location order, and its index buffer: positions and normals
//! always; UVs when a draw is textured or normal-mapped; and the tangent frame when a material
//! has a normal map, computed here by the method the map was baked against:
//! - the seed's formula: T and B as two streams (locations 3 and 4), on the mesh's vertices;
//!   with Gram–Schmidt, the same two streams made orthonormal to N (the shader is the same);
//! - MikkTSpace: one vec4 stream (location 3, w the handedness sign) on vertices re-split
//!   where corners disagree, with a new index list in the same triangle order (so the draw
//!   ranges still hold).

use ash::vk;

use crate::gpu::{Buffer, Staging};
use crate::model::tangents::{mikktspace, seed_gram_schmidt, seed_tangents, TangentMethod};
use crate::model::displacement::{seam_edges, welded, Welded};
use crate::model::{BumpMethod, Material, Object, Subdivision};
use crate::Result;

/// Which frame a draw's normal map reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum NormalKind {
    /// No normal map.
    None,
    /// The seed's T and B.
    Seed,
    /// MikkTSpace's T and sign.
    Mikk,
    /// A derivative bump map: UVs and heights, no tangents.
    Bump,
    /// Parallax occlusion: UVs and heights, no tangents (the frame comes from derivatives).
    Parallax,
    /// Displaced on a CPU-subdivided mesh: the welded displacement UV and direction streams
    /// (locations 3 and 4), shaded by derivative bumps of the same heights.
    Displaced,
    /// Displaced by adaptive tessellation: the same streams, drawn as patches.
    Tessellated,
}

/// The tangent method of an object: that of its first normal-mapped material (a mesh holds
/// one frame); `None` without normal maps or without UVs.
pub fn object_tangents(o: &Object) -> Option<TangentMethod> {
    o.mesh.texcoords.as_ref()?;
    o.mesh.ranges.iter().find_map(|r| {
        let m = &o.mesh.materials[r.material];
        if m.displacement.is_some() || m.solid.is_some() {
            return None;
        }
        match (&m.normal_map, &m.bump_map) {
            (Some(n), _) => Some(n.tangents),
            // A height field made into a normal map shades against MikkTSpace tangents.
            (None, Some(b)) if b.method == BumpMethod::NormalMap => Some(TangentMethod::MikkTSpace),
            _ => None,
        }
    })
}

/// The normal map kind a draw of `m` on `o` uses.
pub fn normal_kind(o: &Object, m: &Material) -> NormalKind {
    // A solid texture's variants perturb no normals: its maps are not applied (upload warns).
    if m.solid.is_some() {
        return NormalKind::None;
    }
    if o.mesh.texcoords.is_some() {
        match (&m.displacement, &m.bump_map) {
            (Some(d), _) if d.subdivide == Subdivision::Adaptive => return NormalKind::Tessellated,
            (Some(_), _) => return NormalKind::Displaced,
            (None, Some(b)) if m.normal_map.is_none() && matches!(b.method, BumpMethod::ParallaxOcclusion { .. }) => return NormalKind::Parallax,
            _ => {}
        }
    }
    let mapped = m.normal_map.is_some() || m.bump_map.as_ref().is_some_and(|b| b.method == BumpMethod::NormalMap);
    match (mapped, object_tangents(o)) {
        (true, Some(TangentMethod::Seed | TangentMethod::SeedGramSchmidt)) => NormalKind::Seed,
        (true, Some(TangentMethod::MikkTSpace)) => NormalKind::Mikk,
        (false, _) if m.bump_map.is_some() && o.mesh.texcoords.is_some() => NormalKind::Bump,
        _ => NormalKind::None,
    }
}

fn bytes_of<T: bytemuck::Pod>(v: &[T]) -> &[u8] {
    bytemuck::cast_slice(v)
}

/// `o`'s seam flags per triangle, for adaptive tessellation (shaders/tessellate.tesc, set 1
/// binding 19), if some draw of it tessellates.
pub fn stage_seams(staging: &mut Staging, o: &Object) -> Result<Option<Buffer>> {
    let tessellated = o.mesh.ranges.iter().any(|r| normal_kind(o, &o.mesh.materials[r.material]) == NormalKind::Tessellated);
    if !tessellated || o.mesh.indices.is_empty() {
        return Ok(None);
    }
    let flags = seam_edges(&o.mesh);
    Ok(Some(staging.buffer(&format!("ashlar seam flags {}", o.name), bytes_of(&flags), vk::BufferUsageFlags::STORAGE_BUFFER)?))
}

/// Stages `o`'s streams and indices; with the welded displacement inputs when it is displaced
/// (the upload's seam report measures the same ones).
pub fn stage(staging: &mut Staging, o: &Object) -> Result<(Vec<Buffer>, Buffer, Option<Welded>)> {
    let m = &o.mesh;
    let vertex = vk::BufferUsageFlags::VERTEX_BUFFER;
    let name = |what: &str| format!("ashlar {what} {}", o.name);
    let uses_uv = m.ranges.iter().any(|r| {
        let mat = &m.materials[r.material];
        // Solid textures and terrains read positions only (their variants ignore units and maps).
        // A tessellated terrain reads its displacement streams, which come with the UVs.
        let own = mat.solid.is_none() && mat.terrain.is_none();
        (own && (!mat.units.is_empty() || mat.normal_map.is_some() || mat.bump_map.is_some())) || ((own || mat.terrain.is_some()) && mat.displacement.is_some())
    });
    let perturbs = |mat: &Material| mat.normal_map.is_some() || mat.bump_map.is_some() || mat.displacement.is_some();
    if m.ranges.iter().any(|r| perturbs(&m.materials[r.material])) && m.texcoords.is_none() {
        log::warn!("`{}` has a normal, bump or displacement map but no texture coordinates; the map is not applied", o.name);
    }
    if let (Some(TangentMethod::MikkTSpace), Some(uv)) = (object_tangents(o), &m.texcoords) {
        let mk = mikktspace(&m.positions, &m.normals, uv, &m.indices).map_err(|e| super::RenderError::Tangents { object: o.name.clone(), message: e.to_string() })?;
        mk.warn_fallbacks(&o.name);
        let streams = vec![
            staging.buffer(&name("positions"), bytes_of(&mk.positions), vertex)?,
            staging.buffer(&name("normals"), bytes_of(&mk.normals), vertex)?,
            staging.buffer(&name("texcoords"), bytes_of(&mk.uvs), vertex)?,
            staging.buffer(&name("tangents"), bytes_of(&mk.tangents), vertex)?,
        ];
        let indices = staging.buffer(&name("indices"), bytes_of(&mk.indices), vk::BufferUsageFlags::INDEX_BUFFER)?;
        return Ok((streams, indices, None));
    }
    let mut displaced = None;
    let mut streams = vec![staging.buffer(&name("positions"), bytes_of(&m.positions), vertex)?, staging.buffer(&name("normals"), bytes_of(&m.normals), vertex)?];
    if uses_uv {
        let zeros;
        let uv: &[[f32; 2]] = match &m.texcoords {
            Some(t) => t,
            None => {
                log::warn!("`{}` has textured materials but no texture coordinates; using (0, 0)", o.name);
                zeros = vec![[0.0f32; 2]; m.positions.len()];
                &zeros
            }
        };
        streams.push(staging.buffer(&name("texcoords"), bytes_of(uv), vertex)?);
        let seed = match object_tangents(o) {
            Some(TangentMethod::Seed) => Some(seed_tangents(&m.positions, &m.normals, uv, &m.indices)),
            Some(TangentMethod::SeedGramSchmidt) => Some(seed_gram_schmidt(&m.positions, &m.normals, uv, &m.indices)),
            _ => None,
        };
        if let Some(t) = seed {
            t.warn_fallbacks(&o.name);
            streams.push(staging.buffer(&name("tangents"), bytes_of(&t.tangents), vertex)?);
            streams.push(staging.buffer(&name("bitangents"), bytes_of(&t.bitangents), vertex)?);
        } else if m.texcoords.is_some() && m.ranges.iter().any(|r| m.materials[r.material].displacement.is_some()) {
            let w = welded(m);
            streams.push(staging.buffer(&name("displacement uvs"), bytes_of(&w.uv), vertex)?);
            streams.push(staging.buffer(&name("displacement directions"), bytes_of(&w.dir), vertex)?);
            displaced = Some(w);
        }
    }
    let indices = staging.buffer(&name("indices"), bytes_of(&m.indices), vk::BufferUsageFlags::INDEX_BUFFER)?;
    Ok((streams, indices, displaced))
}
