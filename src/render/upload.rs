//! Scene data on the GPU: vertex streams, index buffers, textures, samplers and one
//! descriptor set per material. Only what the draws use is uploaded: UVs only for objects with
//! a textured material, only materials some draw range refers to, mips only for samplers that
//! read them.

use std::collections::BTreeMap;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::pipelines::MeshPipeline;
use super::textures;
use super::uniforms::{FrameUniforms, MaterialUniforms};
use crate::gpu::buffer::Buffer;
use crate::gpu::descriptors::{write_uniform, DescriptorPool};
use crate::gpu::sampler::SamplerCache;
use crate::gpu::staging::Staging;
use crate::gpu::texture::Texture as GpuTexture;
use crate::gpu::Device;
use crate::model::texture::Texture;
use crate::model::{DrawRange, Scene};
use crate::{Error, Result};

pub const FRAME_SET: u32 = 0;
pub const MATERIAL_SET: u32 = 1;

pub struct Draw {
    pub range: DrawRange,
    pub units: u32,
    pub set: vk::DescriptorSet,
}

pub struct GpuObject {
    /// Vertex streams in location order: position, normal, and UV when some draw needs it.
    pub streams: Vec<Buffer>,
    pub indices: Buffer,
    pub draws: Vec<Draw>,
}

pub struct GpuScene {
    pub objects: Vec<GpuObject>,
    pub frame_set: vk::DescriptorSet,
    frame: Buffer,
    _materials: Option<Buffer>,
    _textures: Vec<(Texture, bool, GpuTexture)>,
    // Last: the sets above are freed with the pools, and samplers outlive the sets.
    _pools: Vec<DescriptorPool>,
    pub samplers: SamplerCache,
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
    pub fn upload(
        device: &Device,
        pipelines: &BTreeMap<u32, MeshPipeline>,
        scene: &Scene,
        force_cpu_mips: bool,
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
        let frame = Buffer::new(device, "frame uniforms", frame_size, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)?;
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
        // Every device-local buffer goes through one batched copy and one wait.
        let mut staging = Staging::new(device);
        let materials = match slots.is_empty() {
            true => None,
            false => Some(staging.buffer("materials", &material_bytes, vk::BufferUsageFlags::UNIFORM_BUFFER)?),
        };

        let samplers = SamplerCache::new(device);
        let mut textures: Vec<(Texture, bool, GpuTexture)> = Vec::new();
        let mut sets = BTreeMap::new();
        for (&(oi, mi), &slot) in &slots {
            let material = &scene.objects[oi].mesh.materials[mi];
            let units = material.units.len() as u32;
            let pipeline = &pipelines[&units];
            let set = pools[pool_of[&units]].allocate(&pipeline.layout, MATERIAL_SET)?;
            write_uniform(device, set, 0, materials.as_ref().expect("slots exist"), slot as u64 * stride, size);
            for (i, unit) in material.units.iter().enumerate() {
                let mips = unit.sampler.min.uses_mips();
                let found = textures.iter().position(|(t, m, _)| t == &unit.texture && *m == mips);
                let t = match found {
                    Some(t) => t,
                    None => {
                        textures.push((unit.texture.clone(), mips, textures::upload(device, &unit.texture, mips, force_cpu_mips)?));
                        textures.len() - 1
                    }
                };
                let sampler = samplers.get(&unit.sampler)?;
                write_unit(device, set, i as u32, textures[t].2.image.view, sampler);
            }
            sets.insert((oi, mi), (set, units));
        }

        let mut objects = Vec::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            let m = &o.mesh;
            let vertex = vk::BufferUsageFlags::VERTEX_BUFFER;
            let mut streams = vec![
                staging.buffer("positions", bytes_of(&m.positions), vertex)?,
                staging.buffer("normals", bytes_of(&m.normals), vertex)?,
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
                streams.push(staging.buffer("texcoords", bytes_of(uv), vertex)?);
            }
            let indices = staging.buffer("indices", bytes_of(&m.indices), vk::BufferUsageFlags::INDEX_BUFFER)?;
            let draws = m
                .ranges
                .iter()
                .map(|r| {
                    let (set, units) = sets[&(oi, r.material)];
                    Draw { range: *r, units, set }
                })
                .collect();
            objects.push(GpuObject { streams, indices, draws });
        }
        staging.finish()?;
        Ok(Self { objects, frame_set, frame, _materials: materials, _textures: textures, _pools: pools, samplers })
    }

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
    unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
}
