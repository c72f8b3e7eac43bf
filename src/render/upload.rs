//! Scene data on the GPU: vertex streams, index buffers, textures, samplers and one
//! descriptor set per material. Only what the draws use is uploaded: UVs only for objects with
//! a textured material, only materials some draw range refers to, mips only for samplers that
//! read them. Every buffer and texture (with its mip chain) goes into one staging batch.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::conv;
use super::pipelines::MeshPipeline;
use super::textures;
use super::uniforms::{FrameUniforms, MaterialUniforms, ObjectPush};
use crate::gpu::Buffer;
use crate::gpu::descriptors::{write_uniform, DescriptorPool};
use crate::gpu::SamplerCache;
use crate::gpu::Staging;
use crate::gpu::Texture as GpuTexture;
use crate::gpu::Device;
use crate::model::Texture;
use crate::model::{DrawRange, Scene};
use crate::{Error, Result};

/// The descriptor set of per-frame data (camera, lights).
pub const FRAME_SET: u32 = 0;
/// The descriptor set of one material (uniforms and texture units).
pub const MATERIAL_SET: u32 = 1;

/// One draw range with its permutation and material set.
pub struct Draw {
    pub(crate) range: DrawRange,
    pub(crate) units: u32,
    pub(crate) set: vk::DescriptorSet,
}

/// One object's buffers and draws.
pub struct GpuObject {
    /// Vertex streams in location order: position, normal, and UV when some draw needs it.
    pub(crate) streams: Vec<Buffer>,
    pub(crate) indices: Buffer,
    pub(crate) draws: Vec<Draw>,
    pub(crate) push: ObjectPush,
}

/// Everything a scene uploaded.
pub struct GpuScene {
    pub(crate) objects: Vec<GpuObject>,
    pub(crate) frame_set: vk::DescriptorSet,
    frame: Buffer,
    _materials: Option<Buffer>,
    pub(crate) textures: Vec<(Texture, bool, Arc<GpuTexture>)>,
    // Last: the sets above are freed with the pools, and samplers outlive the sets.
    _pools: Vec<DescriptorPool>,
    _samplers: Arc<SamplerCache>,
}

fn bytes_of<T: bytemuck::Pod>(v: &[T]) -> &[u8] {
    bytemuck::cast_slice(v)
}

/// The unit count of each material a draw uses: which pipelines the scene needs.
pub fn used_unit_counts(scene: &Scene) -> Vec<u32> {
    let mut v: Vec<u32> = scene
        .objects
        .iter()
        .flat_map(|o| o.mesh.ranges.iter().map(|r| o.mesh.materials[r.material].units.len() as u32))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

impl GpuScene {
    /// Makes the scene's buffers, textures and descriptor sets, staging every upload into
    /// `staging` (which the caller submits or records).
    pub fn upload(
        device: &Device,
        pipelines: &BTreeMap<u32, Arc<MeshPipeline>>,
        samplers: &Arc<SamplerCache>,
        scene: &Scene,
        force_cpu_mips: bool,
        staging: &mut Staging,
    ) -> Result<Self> {
        // Every (object, material) pair that a draw range uses gets one uniform slot and set.
        let mut slots: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            for r in &o.mesh.ranges {
                let next = slots.len();
                slots.entry((oi, r.material)).or_insert(next);
            }
        }
        let units_of = |oi: usize, mi: usize| scene.objects[oi].mesh.materials[mi].units.len() as u32;
        let mut pools = Vec::new();
        let mut pool_of = BTreeMap::new();
        for (units, p) in pipelines {
            let count = slots.keys().filter(|&&(oi, mi)| units_of(oi, mi) == *units).count() as u32;
            let sets: &[(u32, u32)] = if pools.is_empty() { &[(FRAME_SET, 1), (MATERIAL_SET, count)] } else { &[(MATERIAL_SET, count)] };
            pool_of.insert(*units, pools.len());
            pools.push(DescriptorPool::new(device, &p.layout, sets)?);
        }
        let any = pipelines.values().next().ok_or_else(|| Error::Usage("the scene draws nothing".into()))?;

        let frame_size = std::mem::size_of::<FrameUniforms>() as u64;
        let frame = Buffer::new(device, "ashlar frame uniforms", frame_size, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)?;
        // Set 0 is defined identically in every permutation, so one set serves them all.
        let frame_set = pools[0].allocate(&any.layout, FRAME_SET)?;
        write_uniform(device, frame_set, 0, &frame, 0, frame_size);

        // One buffer for all materials, each at an offset the device's alignment allows.
        let align = device.limits().min_uniform_buffer_offset_alignment.max(1);
        let size = std::mem::size_of::<MaterialUniforms>() as u64;
        let stride = size.div_ceil(align) * align;
        let mut material_bytes = vec![0u8; (stride * slots.len() as u64) as usize];
        for (&(oi, mi), &slot) in &slots {
            let u = MaterialUniforms::from(&scene.objects[oi].mesh.materials[mi]);
            let at = slot * stride as usize;
            material_bytes[at..at + size as usize].copy_from_slice(bytemuck::bytes_of(&u));
        }
        let materials = match slots.is_empty() {
            true => None,
            false => Some(staging.buffer("ashlar materials", &material_bytes, vk::BufferUsageFlags::UNIFORM_BUFFER)?),
        };

        let mut textures: Vec<(Texture, bool, Arc<GpuTexture>)> = Vec::new();
        let mut sets = BTreeMap::new();
        for (&(oi, mi), &slot) in &slots {
            let material = &scene.objects[oi].mesh.materials[mi];
            let units = material.units.len() as u32;
            let pipeline = &pipelines[&units];
            let set = pools[pool_of[&units]].allocate(&pipeline.layout, MATERIAL_SET)?;
            device.set_name(set, &format!("ashlar material {} of {}", material.name, scene.objects[oi].name));
            write_uniform(device, set, 0, materials.as_ref().expect("slots exist"), slot as u64 * stride, size);
            for (i, unit) in material.units.iter().enumerate() {
                let mips = unit.sampler.min.uses_mips();
                let found = textures.iter().position(|(t, m, _)| t == &unit.texture && *m == mips);
                let t = match found {
                    Some(t) => t,
                    None => {
                        let name = format!("ashlar texture {} unit {i}", textures::label(&unit.texture));
                        let gpu = textures::stage(device, staging, &name, &unit.texture, mips, force_cpu_mips)?;
                        textures.push((unit.texture.clone(), mips, gpu));
                        textures.len() - 1
                    }
                };
                let name = format!("ashlar sampler {:?}/{} unit {i}", unit.sampler.mag, unit.sampler.min.name());
                let sampler = samplers.get(&conv::sampler(&unit.sampler), &name)?;
                write_unit(device, set, i as u32, textures[t].2.image.view(), sampler);
            }
            sets.insert((oi, mi), (set, units));
        }

        let mut objects = Vec::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            let m = &o.mesh;
            let vertex = vk::BufferUsageFlags::VERTEX_BUFFER;
            let mut streams = vec![
                staging.buffer(&format!("ashlar positions {}", o.name), bytes_of(&m.positions), vertex)?,
                staging.buffer(&format!("ashlar normals {}", o.name), bytes_of(&m.normals), vertex)?,
            ];
            let textured = m.ranges.iter().any(|r| !m.materials[r.material].units.is_empty());
            if textured {
                let zeros;
                let uv: &[[f32; 2]] = match &m.texcoords {
                    Some(t) => t,
                    None => {
                        log::warn!("`{}` has textured materials but no texture coordinates; using (0, 0)", o.name);
                        zeros = vec![[0.0f32; 2]; m.positions.len()];
                        &zeros
                    }
                };
                streams.push(staging.buffer(&format!("ashlar texcoords {}", o.name), bytes_of(uv), vertex)?);
            }
            let indices = staging.buffer(&format!("ashlar indices {}", o.name), bytes_of(&m.indices), vk::BufferUsageFlags::INDEX_BUFFER)?;
            let draws = m
                .ranges
                .iter()
                .map(|r| {
                    let (set, units) = sets[&(oi, r.material)];
                    Draw { range: *r, units, set }
                })
                .collect();
            objects.push(GpuObject { streams, indices, draws, push: ObjectPush::new(o.transform) });
        }
        Ok(Self { objects, frame_set, frame, _materials: materials, textures, _pools: pools, _samplers: samplers.clone() })
    }

    /// Writes the frame uniforms (host-visible: seen by every later submit).
    pub fn set_frame(&mut self, u: &FrameUniforms) -> Result<()> {
        Ok(self.frame.write(0, bytemuck::bytes_of(u))?)
    }
}

/// Unit `i`: its texture at binding 1 + 2i and its sampler at 2 + 2i (see shaders/units.glsl).
fn write_unit(device: &Device, set: vk::DescriptorSet, i: u32, view: vk::ImageView, sampler: vk::Sampler) {
    let image = [vk::DescriptorImageInfo { sampler: vk::Sampler::null(), image_view: view, image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL }];
    let samp = [vk::DescriptorImageInfo { sampler, image_view: vk::ImageView::null(), image_layout: vk::ImageLayout::UNDEFINED }];
    let writes = [
        vk::WriteDescriptorSet::default().dst_set(set).dst_binding(1 + 2 * i).descriptor_type(vk::DescriptorType::SAMPLED_IMAGE).image_info(&image),
        vk::WriteDescriptorSet::default().dst_set(set).dst_binding(2 + 2 * i).descriptor_type(vk::DescriptorType::SAMPLER).image_info(&samp),
    ];
    // SAFETY: the set is not in use by any pending command buffer (just allocated), and the
    // view and sampler are alive for as long as the set (the scene holds both).
    unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
}
