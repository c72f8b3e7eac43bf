//! Scene data on the GPU: vertex streams, index buffers, textures, samplers and one
//! descriptor set per material. Only what the draws use is uploaded: UVs only for objects with
//! a textured material, only materials some draw range refers to, mips only for samplers that
//! read them. Every buffer and texture (with its mip chain) goes into one staging batch.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::conv;
use super::ibl::GlossyLobes;
use super::pipelines::{MeshPipeline, Permutation};
use super::shaders::binding;
use super::noise::NoiseImagePipeline;
use super::terrain::{self as terrain_gpu, TerrainKind, TerrainUniforms};
use super::solid::{self, SolidVoxelizer, SolidKind, SolidUniforms, Volume};
use super::height_normal::{self, HeightToNormal};
use super::streams::{self, normal_kind, NormalKind};
use super::textures;
use super::uniforms::{FrameUniforms, MaterialUniforms, ObjectPush};
use crate::gpu::Buffer;
use crate::gpu::descriptors::{write_buffer, write_image, write_sampler, write_uniform, DescriptorPool, PipelineLayout};
use crate::gpu::SamplerCache;
use crate::gpu::Staging;
use crate::gpu::Texture as GpuTexture;
use crate::gpu::Device;
use crate::model::{AlphaMode, Texture};
use crate::model::displacement::{sample_level, seam_gap, Welded};
use crate::model::{DrawRange, EnvMode, Material, Object, ObjectEnvironment, SamplerDesc, Scene};
use crate::Result;

// The sets and bindings, from the table the shaders are compiled with (shaders/permutations.rs).
/// The descriptor set of per-frame data (camera, lights).
pub const FRAME_SET: u32 = binding::SET_FRAME;
/// The descriptor set of one material (uniforms and texture units).
pub const MATERIAL_SET: u32 = binding::SET_MATERIAL;
/// The normal map's texture binding in the material set (its sampler is the next one).
pub const NORMAL_MAP_BINDING: u32 = binding::NORMAL_MAP;
/// The seam flags adaptive tessellation reads (shaders/tessellate.tesc).
pub const SEAMS_BINDING: u32 = binding::SEAMS;
/// A stored solid texture's 3D image (its sampler is the next binding).
pub const SOLID_BINDING: u32 = binding::SOLID;
/// A terrain's field texture; its colour (ramp or layers) and detail follow, each with its
/// sampler (see shaders/terrain.glsl).
pub const TERRAIN_BINDING: u32 = binding::TERRAIN;

/// What an upload may use besides the scene: the device, the renderer's shared samplers, and
/// the compute passes it makes only when a scene needs them.
#[derive(Clone, Copy)]
pub struct UploadContext<'a> {
    /// The device uploaded to.
    pub device: &'a Device,
    /// The renderer's samplers, shared by every scene.
    pub samplers: &'a Arc<SamplerCache>,
    /// Mip chains on the CPU even where the format can be blitted.
    pub force_cpu_mips: bool,
    /// The height-to-normal pass, made on first use.
    pub height_to_normal: &'a dyn Fn() -> Result<Arc<HeightToNormal>, crate::gpu::GpuError>,
    /// The solid-texture voxelising pass, made on first use.
    pub solid_voxelizer: &'a dyn Fn() -> Result<Arc<SolidVoxelizer>, crate::gpu::GpuError>,
    /// The noise-image pass, made on first use.
    pub noise: &'a dyn Fn() -> Result<Arc<NoiseImagePipeline>, crate::gpu::GpuError>,
}

/// One draw range with its permutation, material set and environment set.
pub struct Draw {
    pub(crate) range: DrawRange,
    pub(crate) permutation: Permutation,
    pub(crate) set: vk::DescriptorSet,
    /// Set 2, for permutations that look up the environment.
    pub(crate) env: Option<vk::DescriptorSet>,
    /// The mean of the range's placed vertices, for blended draws, which are sorted by its depth.
    pub(crate) centroid: Option<glam::Vec3>,
}

/// One object's buffers and draws.
pub struct GpuObject {
    /// Vertex streams in location order: position, normal, and UV when some draw needs it.
    pub(crate) streams: Vec<Buffer>,
    pub(crate) indices: Buffer,
    pub(crate) draws: Vec<Draw>,
    pub(crate) push: ObjectPush,
    /// Seam flags per triangle, read by tessellated draws' sets.
    _seams: Option<Buffer>,
}

/// The environment sets a scene's draws read: the scene's, and each material's own (MTL
/// `refl`), with the glossy lobes each prefiltered.
#[derive(Default)]
pub struct EnvSets {
    /// The scene's `[environment]`.
    pub scene: Option<(vk::DescriptorSet, GlossyLobes)>,
    /// By (object, material) index.
    pub materials: BTreeMap<(usize, usize), (vk::DescriptorSet, GlossyLobes)>,
}

/// Everything a scene uploaded.
pub struct GpuScene {
    pub(crate) objects: Vec<GpuObject>,
    /// Set 0 for the skybox, if it is drawn.
    pub(crate) frame_set: Option<vk::DescriptorSet>,
    /// Set 0 for each mesh pipeline, made from its own layout.
    pub(crate) frame_sets: BTreeMap<Permutation, vk::DescriptorSet>,
    frame: Buffer,
    _materials: Option<Buffer>,
    pub(crate) textures: Vec<(Texture, bool, Arc<GpuTexture>)>,
    /// Stored solid textures' 3D images.
    pub(crate) volumes: Vec<Arc<GpuTexture>>,
    /// Terrains' field, colour and detail textures.
    _terrain_textures: Vec<Arc<GpuTexture>>,
    /// What the upload found worth reporting (displacement seams, solid textures).
    pub(crate) notes: Vec<String>,
    // Last: the sets above are freed with the pools, and samplers outlive the sets.
    _pools: Vec<DescriptorPool>,
    _samplers: Arc<SamplerCache>,
}

/// The unit count of each material a draw uses (0 for solid textures and terrains, whose
/// variants sample no units), in increasing order.
pub fn used_unit_counts(scene: &Scene) -> Vec<u32> {
    let env = scene.environment.is_some();
    let mut v: Vec<u32> = scene
        .objects
        .iter()
        .flat_map(|o| o.mesh.ranges.iter().map(move |r| (o, &o.mesh.materials[r.material])))
        .map(|(o, m)| if permutation_of(o, m, env).textured { m.units.len() as u32 } else { 0 })
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Whether object `o`'s material `m` looks up an environment: its own `[object.environment]`,
/// or the material's MTL `refl`.
pub fn uses_environment(o: &Object, m: &Material, scene_env: bool) -> bool {
    o.environment.is_some() || m.environment.as_ref().is_some_and(|e| e.image.is_some()) || (m.reflects && scene_env)
}

/// The permutation of each (object, material) a draw uses: which pipelines the scene needs.
pub fn used_permutations(scene: &Scene) -> Vec<Permutation> {
    let mut v: Vec<Permutation> = scene
        .objects
        .iter()
        .flat_map(|o| o.mesh.ranges.iter().map(move |r| permutation_of(o, &o.mesh.materials[r.material], scene.environment.is_some())))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

fn permutation_of(o: &Object, m: &Material, scene_env: bool) -> Permutation {
    let env = uses_environment(o, m, scene_env);
    let (terrain, detail) = TerrainKind::of(m);
    match SolidKind::of(m.solid.as_ref()) {
        SolidKind::None if terrain == TerrainKind::None => {
            Permutation { textured: !m.units.is_empty(), env, normal: normal_kind(o, m), alpha: o.alpha_of(m), solid: SolidKind::None, terrain, detail }
        }
        // Solid textures' and terrains' variants have no units and cut nothing out (see
        // `solid_warnings`); a terrain's own shading wins over a solid texture.
        solid => {
            let alpha = match o.alpha_of(m) {
                AlphaMode::Cutout => AlphaMode::Opaque,
                a => a,
            };
            let solid = if terrain == TerrainKind::None { solid } else { SolidKind::None };
            // A tessellated terrain (`method = "tessellation"`) is raised in the tessellation stages.
            let normal = if terrain != TerrainKind::None && m.displacement.is_some() { normal_kind(o, m) } else { NormalKind::None };
            Permutation { textured: false, env, normal, alpha, solid, terrain, detail }
        }
    }
}

/// What a solid texture or a terrain's shading replaces on `m`, said once per material.
fn solid_warnings(o: &Object, m: &Material) {
    let mut dropped = Vec::new();
    if !m.units.is_empty() {
        dropped.push(format!("{} texture unit(s)", m.units.len()));
    }
    // A terrain's displacement is its own tessellation; a solid texture drops any.
    let displaced = m.displacement.is_some() && m.terrain.is_none();
    for (has, what) in [(m.normal_map.is_some(), "normal map"), (m.bump_map.is_some(), "bump map"), (displaced, "displacement")] {
        if has {
            dropped.push(what.to_string());
        }
    }
    if !dropped.is_empty() {
        let what = if m.terrain.is_some() { "terrain shading" } else { "solid texture" };
        log::warn!("`{}`, material `{}`: its {what} replaces its {}, which are not applied", o.name, m.name, dropped.join(", "));
    }
}

impl GpuScene {
    /// Makes the scene's buffers, textures and descriptor sets, staging every upload into
    /// `staging` (which the caller submits or records). Each pipeline gets a frame set of its
    /// own layout, and the skybox one of `sky_layout`'s.
    pub fn upload(
        cx: UploadContext,
        sky_layout: Option<&PipelineLayout>,
        pipelines: &BTreeMap<Permutation, Arc<MeshPipeline>>,
        scene: &Scene,
        envs: &EnvSets,
        staging: &mut Staging,
    ) -> Result<Self> {
        let UploadContext { device, samplers, force_cpu_mips, height_to_normal, solid_voxelizer, noise } = cx;
        // Every (object, material) pair that a draw range uses gets one uniform slot and set.
        let mut slots: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            for r in &o.mesh.ranges {
                let next = slots.len();
                slots.entry((oi, r.material)).or_insert(next);
            }
        }
        // A scene built in code may hold more units than the slots (a scene file cannot):
        // refused before anything is staged.
        for &(oi, mi) in slots.keys() {
            let m = &scene.objects[oi].mesh.materials[mi];
            if m.units.len() > binding::MAX_UNITS as usize {
                let why = format!("material {} has {} texture units; at most {} are supported", m.name, m.units.len(), binding::MAX_UNITS);
                return Err(crate::gpu::GpuError::Unsupported(why).into());
            }
        }
        let scene_env = scene.environment.is_some();
        let perm_of = |oi: usize, mi: usize| permutation_of(&scene.objects[oi], &scene.objects[oi].mesh.materials[mi], scene_env);
        let mut pools = Vec::new();
        let mut pool_of = BTreeMap::new();
        for (perm, p) in pipelines {
            let count = slots.keys().filter(|&&(oi, mi)| perm_of(oi, mi) == *perm).count() as u32;
            pool_of.insert(*perm, pools.len());
            pools.push(DescriptorPool::new(device, &p.layout, &[(MATERIAL_SET, count), (FRAME_SET, 1)])?);
        }

        let frame_size = std::mem::size_of::<FrameUniforms>() as u64;
        let frame = Buffer::new(device, "ashlar frame uniforms", frame_size, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)?;
        // Set 0 holds the same data for every pipeline, but its layout names the stages that
        // read it (tessellated pipelines add two), and a set must match the layout it is bound
        // with: one set per pipeline, all pointing at the one buffer, and one for the skybox.
        let frame_set = match sky_layout {
            Some(layout) => {
                let pool = DescriptorPool::new(device, layout, &[(FRAME_SET, 1)])?;
                let set = pool.allocate(layout, FRAME_SET)?;
                write_uniform(device, set, 0, &frame, 0, frame_size);
                pools.push(pool);
                Some(set)
            }
            None => None,
        };
        let mut frame_sets = BTreeMap::new();
        for (perm, p) in pipelines {
            let set = pools[pool_of[perm]].allocate(&p.layout, FRAME_SET)?;
            write_uniform(device, set, 0, &frame, 0, frame_size);
            frame_sets.insert(*perm, set);
        }

        let env_of = |oi: usize, mi: usize| envs.materials.get(&(oi, mi)).or(envs.scene.as_ref());
        // One buffer for all materials, each at an offset the device's alignment allows.
        let align = device.limits().min_uniform_buffer_offset_alignment.max(1);
        let size = std::mem::size_of::<MaterialUniforms>() as u64;
        let stride = size.div_ceil(align) * align;
        let mut material_bytes = vec![0u8; (stride * slots.len() as u64) as usize];
        for (&(oi, mi), &slot) in &slots {
            let o = &scene.objects[oi];
            let m = &o.mesh.materials[mi];
            let u = match uses_environment(o, m, scene_env) {
                true => {
                    let Some((_, lobes)) = env_of(oi, mi) else {
                        return Err(super::RenderError::NoEnvironment { object: o.name.clone() }.into());
                    };
                    MaterialUniforms::from(m).with_environment(Some(&environment_of(o, m)), m.shininess, lobes)
                }
                false => MaterialUniforms::from(m),
            };
            let u = match (&m.displacement, normal_kind(o, m)) {
                (Some(d), kind @ (NormalKind::Displaced | NormalKind::Tessellated)) => {
                    if m.normal_map.is_some() || m.bump_map.is_some() {
                        log::warn!("`{}`, material `{}`: displaced, so shaded by the displacement's heights; its normal or bump map is not applied", o.name, m.name);
                    }
                    // Tessellated vertices read level 0: a level per patch would differ across
                    // the edges patches share and crack them; one level for the mesh is all a
                    // crack-free choice can be, and the mesh's own spacing says nothing of the
                    // tessellated one.
                    let level = match kind {
                        NormalKind::Tessellated => 0.0,
                        _ => sample_level(&o.mesh, source_size(&d.texture.source)),
                    };
                    u.with_displacement(d, level)
                }
                _ => u.with_normal_map(m.normal_map.as_ref(), m.bump_map.as_ref()),
            };
            let mut u = u;
            u.flags[1] = (o.alpha_of(m) == AlphaMode::Blend) as u32;
            if let Some(t) = &m.terrain {
                u.terrain = TerrainUniforms::new(t);
            }
            if let Some(s) = m.solid.as_ref().filter(|_| m.terrain.is_none()) {
                solid_warnings(o, m);
                let frame = solid::frame_of(&o.mesh);
                let voxels = match &s.storage {
                    crate::model::SolidStorage::Procedural => None,
                    crate::model::SolidStorage::Voxels { resolution } => Some(frame.voxels(*resolution)),
                    crate::model::SolidStorage::Raw { size, .. } => Some(*size),
                };
                u.solid = SolidUniforms::new(s, &frame, voxels);
            }
            let at = slot * stride as usize;
            material_bytes[at..at + size as usize].copy_from_slice(bytemuck::bytes_of(&u));
        }
        let materials = match slots.is_empty() {
            true => None,
            false => Some(staging.buffer("ashlar materials", &material_bytes, vk::BufferUsageFlags::UNIFORM_BUFFER)?),
        };

        let mut textures: Vec<(Texture, bool, Arc<GpuTexture>)> = Vec::new();
        let mut generated: Vec<((Texture, u32), Arc<GpuTexture>)> = Vec::new();
        let mut sets = BTreeMap::new();
        let mut volumes: Vec<((crate::model::SolidTexture, crate::model::SolidFrame), Volume)> = Vec::new();
        let mut notes = Vec::new();
        let mut terrain_textures = Vec::new();
        for (&(oi, mi), &slot) in &slots {
            let material = &scene.objects[oi].mesh.materials[mi];
            let perm = perm_of(oi, mi);
            let pipeline = &pipelines[&perm];
            let set = pools[pool_of[&perm]].allocate(&pipeline.layout, MATERIAL_SET)?;
            device.set_name(set, &format!("ashlar material {} of {}", material.name, scene.objects[oi].name));
            write_uniform(device, set, binding::MATERIAL, materials.as_ref().expect("slots exist"), slot as u64 * stride, size);
            // Each distinct (texture, mips) is staged once, whichever unit or map uses it.
            let mut texture_of = |texture: &Texture, mips: bool, what: &str| -> Result<Arc<GpuTexture>> {
                if let Some((_, _, g)) = textures.iter().find(|(t, m, _)| t == texture && *m == mips) {
                    return Ok(g.clone());
                }
                let name = format!("ashlar {what} {}", textures::label(texture));
                let gpu = textures::stage(device, staging, &name, texture, mips, force_cpu_mips, noise)?;
                textures.push((texture.clone(), mips, gpu.clone()));
                Ok(gpu)
            };
            if let Some(t) = material.terrain.as_ref() {
                let o = &scene.objects[oi];
                solid_warnings(o, material);
                // Staged before the terrain's own textures: the texture cache borrows the batch.
                let heights = match (perm.normal, &material.displacement) {
                    (NormalKind::Tessellated, Some(d)) => Some(texture_of(&d.texture, true, "terrain heights")?),
                    _ => None,
                };
                let made = terrain_gpu::stage(device, staging, &format!("ashlar terrain {}", o.name), t)?;
                let clamp = crate::gpu::SamplerInfo { address: [vk::SamplerAddressMode::CLAMP_TO_EDGE; 3], ..Default::default() };
                let repeat = crate::gpu::SamplerInfo::default();
                let bindings = [(Some(&made.field), clamp, "field"), (made.color.as_ref(), if perm.terrain == TerrainKind::Ramp { clamp } else { repeat }, "colour"), (made.detail.as_ref(), repeat, "detail")];
                for (k, (texture, info, what)) in bindings.into_iter().enumerate() {
                    let Some(texture) = texture else { continue };
                    let binding = TERRAIN_BINDING + 2 * k as u32;
                    let sampler = samplers.get(&info, &format!("ashlar terrain {what} sampler"))?;
                    write_image(device, set, binding, vk::DescriptorType::SAMPLED_IMAGE, texture.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
                    write_sampler(device, set, binding + 1, sampler);
                    terrain_textures.push(texture.clone());
                }
                notes.push(format!("terrain {} ({}): {}x{} field, {} bytes of textures", o.name, o.terrain.as_ref().map_or("", |t| t.source.as_str()), t.field.width, t.field.height, made.bytes));
                if let Some(heights) = heights {
                    // The heights the evaluation stage raises the patches by, in the normal map's bindings.
                    let sampler = samplers.get(&conv::sampler(&SamplerDesc::default()), "ashlar normal-map sampler")?;
                    write_image(device, set, NORMAL_MAP_BINDING, vk::DescriptorType::SAMPLED_IMAGE, heights.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
                    write_sampler(device, set, NORMAL_MAP_BINDING + 1, sampler);
                    notes.push(format!("terrain {}: tessellated from {} patches, edges of {} px", o.name, o.mesh.indices.len() / 3, super::uniforms::TESS_EDGE_PIXELS));
                }
                let env = if perm.env { env_of(oi, mi).map(|e| e.0) } else { None };
                sets.insert((oi, mi), (set, perm, env));
                continue;
            }
            if let Some(s) = material.solid.as_ref() {
                let o = &scene.objects[oi];
                let frame = solid::frame_of(&o.mesh);
                let pattern = format!("{:?}", s.pattern).to_lowercase();
                if perm.solid == SolidKind::Stored {
                    let key = (s.clone(), frame);
                    let at = match volumes.iter().position(|(k, _)| *k == key) {
                        Some(at) => at,
                        None => {
                            let v = solid::stage_volume(device, solid_voxelizer, staging, &format!("solid {pattern} of {}", o.name), s, &frame)?;
                            notes.push(v.note.clone());
                            volumes.push((key, v));
                            volumes.len() - 1
                        }
                    };
                    let info = crate::gpu::SamplerInfo { address: [vk::SamplerAddressMode::CLAMP_TO_EDGE; 3], ..Default::default() };
                    let sampler = samplers.get(&info, "ashlar solid-texture sampler")?;
                    write_image(device, set, SOLID_BINDING, vk::DescriptorType::SAMPLED_IMAGE, volumes[at].1.texture.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
                    write_sampler(device, set, SOLID_BINDING + 1, sampler);
                } else {
                    let note = format!("solid {pattern} of {}: procedural, per fragment; no image, 0 bytes", o.name);
                    if !notes.contains(&note) {
                        notes.push(note);
                    }
                }
                let env = if perm.env { env_of(oi, mi).map(|e| e.0) } else { None };
                sets.insert((oi, mi), (set, perm, env));
                continue;
            }
            let mut written = Vec::new();
            for (i, unit) in material.units.iter().enumerate() {
                let gpu = texture_of(&unit.texture, unit.sampler.min.uses_mips(), &format!("texture unit {i}"))?;
                let name = format!("ashlar sampler {:?}/{} unit {i}", unit.sampler.mag, unit.sampler.min.name());
                let sampler = samplers.get(&conv::sampler(&unit.sampler), &name)?;
                write_unit(device, set, i as u32, gpu.view(), sampler);
                written.push((gpu.view(), sampler));
            }
            // A textured variant binds every slot; those past the count (never sampled) hold unit 0.
            if let Some(&(view, sampler)) = written.first() {
                for i in written.len() as u32..binding::MAX_UNITS {
                    write_unit(device, set, i, view, sampler);
                }
            }
            // The texture in the normal map's bindings: the normal map, the normal map made
            // from a height field on the GPU, or the heights themselves (derivative bumps).
            let source = match (&material.normal_map, &material.bump_map, perm.normal) {
                (_, _, NormalKind::None) => None,
                (_, _, NormalKind::Displaced | NormalKind::Tessellated) => material.displacement.as_ref().map(|d| (&d.texture, None)),
                (_, Some(b), NormalKind::Bump | NormalKind::Parallax) => Some((&b.texture, None)),
                (Some(n), _, _) => Some((&n.texture, None)),
                (None, Some(b), _) => Some((&b.texture, Some(b.scale))),
                (None, None, _) => None,
            };
            if let Some((texture, to_normals)) = source {
                // Heights made into normals need no chain of their own: the result gets one.
                let mut gpu = texture_of(texture, to_normals.is_none(), "normal map")?;
                if let Some(scale) = to_normals {
                    let key = (texture.clone(), scale.to_bits());
                    gpu = match generated.iter().find(|(k, _)| *k == key) {
                        Some((_, g)) => g.clone(),
                        None => {
                            let name = format!("ashlar normals from {}", textures::label(texture));
                            let g = height_normal::stage(device, height_to_normal()?, samplers, staging, &name, gpu, scale)?;
                            generated.push((key, g.clone()));
                            g
                        }
                    };
                }
                let sampler = samplers.get(&conv::sampler(&SamplerDesc::default()), "ashlar normal-map sampler")?;
                write_image(device, set, NORMAL_MAP_BINDING, vk::DescriptorType::SAMPLED_IMAGE, gpu.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
                write_sampler(device, set, NORMAL_MAP_BINDING + 1, sampler);
            }
            let env = if perm.env { env_of(oi, mi).map(|e| e.0) } else { None };
            sets.insert((oi, mi), (set, perm, env));
        }
        let mut objects = Vec::new();
        let max_texture = device.limits().max_image_dimension2_d;
        for (oi, o) in scene.objects.iter().enumerate() {
            let m = &o.mesh;
            let (streams, indices, welded) = streams::stage(staging, o)?;
            if let Some(note) = welded.as_ref().and_then(|w| seam_report(o, w, max_texture)) {
                notes.push(note);
            }
            let seams = streams::stage_seams(staging, o)?;
            let draws: Vec<Draw> = m
                .ranges
                .iter()
                .map(|r| {
                    let (set, permutation, env) = sets[&(oi, r.material)];
                    // Only blended draws are sorted, so only they need the pass over their vertices.
                    let centroid = (permutation.alpha == AlphaMode::Blend).then(|| centroid(o, r));
                    Draw { range: *r, permutation, set, env, centroid }
                })
                .collect();
            if let Some(seams) = &seams {
                // Each tessellated material set reads the object's flags; a set is written once
                // however many ranges share it, before any command buffer uses it.
                let mut written = std::collections::BTreeSet::new();
                for d in draws.iter().filter(|d| d.permutation.normal == NormalKind::Tessellated) {
                    if written.insert(d.set) {
                        write_buffer(device, d.set, SEAMS_BINDING, vk::DescriptorType::STORAGE_BUFFER, seams.raw(), 0, vk::WHOLE_SIZE);
                    }
                }
            }
            if o.terrain.is_some() {
                let bytes: u64 = streams.iter().map(|b| b.size()).sum::<u64>() + indices.size();
                notes.push(format!("terrain {}: {} vertices, {} triangles, {bytes} bytes of vertex and index buffers uploaded", o.name, m.positions.len(), m.indices.len() / 3));
            }
            objects.push(GpuObject { streams, indices, draws, push: ObjectPush::new(o.transform), _seams: seams });
        }
        textures.extend(generated.into_iter().map(|((t, _), g)| (t, true, g)));
        let volumes = volumes.into_iter().map(|(_, v)| v.texture).collect();
        Ok(Self { objects, frame_set, frame_sets, frame, _materials: materials, textures, volumes, _terrain_textures: terrain_textures, notes, _pools: pools, _samplers: samplers.clone() })
    }

    /// Writes the frame uniforms (host-visible: seen by every later submit).
    pub fn set_frame(&mut self, u: &FrameUniforms) -> Result<()> {
        Ok(self.frame.write(0, bytemuck::bytes_of(u))?)
    }
}

/// The environment lookup of object `o`'s material `m`: the object's own table, or else
/// the material's MTL `refl` as a mirror weighted by its mix.
fn environment_of(o: &Object, m: &Material) -> ObjectEnvironment {
    match (&o.environment, &m.environment) {
        (Some(e), _) => *e,
        (None, Some(me)) => ObjectEnvironment { mode: EnvMode::Reflect, mix: me.mix, ..ObjectEnvironment::default() },
        // MTL illum 3-7: the scene's environment, mirrored by Ks.
        (None, None) => ObjectEnvironment { mode: EnvMode::Reflect, mix: m.specular.into_iter().fold(0.0f32, f32::max).clamp(0.0, 1.0), ..ObjectEnvironment::default() },
    }
}

/// The report line for `o`'s displaced materials: the largest gap between displaced vertices
/// that share a position, with the welded inputs `w` its streams hold and without; `None`
/// without displacement.
fn seam_report(o: &Object, w: &Welded, max_texture: u32) -> Option<String> {
    let d = o.mesh.ranges.iter().find_map(|r| o.mesh.materials[r.material].displacement.as_ref())?;
    // A decoded image is measured where it is; other sources are made once for the purpose.
    let made;
    let heights = match &d.texture.source {
        crate::model::TextureSource::Image { image, .. } => &**image,
        source => match crate::model::load_source(source, false, d.texture.color_space, max_texture) {
            Ok(h) => {
                made = h;
                &made
            }
            Err(e) => return Some(format!("displacement of {}: seams not measured ({e})", o.name)),
        },
    };
    let gap = seam_gap(&o.mesh, o.transform, w, heights, d.texture.flip_y, d.scale, d.bias);
    Some(format!(
        "displacement of {}: {} triangles, {} shared positions; largest seam gap {:.3e} (unwelded it would be {:.3e}), world units",
        o.name,
        o.mesh.indices.len() / 3,
        w.shared,
        gap.welded,
        gap.unwelded
    ))
}

/// The larger side of a texture source, for choosing levels (1 when unknown).
pub(crate) fn source_size(source: &crate::model::TextureSource) -> u32 {
    use crate::model::TextureSource::*;
    match source {
        Image { image, .. } => image.width.max(image.height),
        Checkerboard { size, .. } | NormalBumps { size, .. } | HeightBumps { size, .. } | Noise { size, .. } => *size,
        Texels { width, height, .. } => (*width).max(*height),
        // Not decoded yet (a scene built in code): the header says.
        File(p) => image::image_dimensions(p).map_or(1, |(w, h)| w.max(h)),
        Solid(_) => 1,
    }
}

/// The mean of the placed vertices `r` draws (each index once per use; the origin if none).
fn centroid(o: &Object, r: &DrawRange) -> glam::Vec3 {
    let indices = &o.mesh.indices[r.first as usize..(r.first + r.count) as usize];
    let sum: glam::DVec3 = indices.iter().map(|&i| glam::Vec3::from(o.mesh.positions[i as usize]).as_dvec3()).sum();
    let mean = (sum / indices.len().max(1) as f64).as_vec3();
    o.transform.transform_point3(mean)
}

/// Unit `i`: its texture at `binding::UNIT + 2i` and its sampler after it (see shaders/units.glsl).
fn write_unit(device: &Device, set: vk::DescriptorSet, i: u32, view: vk::ImageView, sampler: vk::Sampler) {
    write_image(device, set, binding::UNIT + 2 * i, vk::DescriptorType::SAMPLED_IMAGE, view, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    write_sampler(device, set, binding::UNIT + 2 * i + 1, sampler);
}
