//! Scene data on the GPU: vertex streams, index buffers and one descriptor set per material.
//! Only what the draws use is uploaded: positions and normals (no UVs until a textured
//! permutation reads them), and only materials that some draw range refers to.

use std::collections::BTreeMap;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::uniforms::{FrameUniforms, MaterialUniforms};
use crate::gpu::buffer::Buffer;
use crate::gpu::descriptors::{write_uniform, DescriptorPool, PipelineLayout};
use crate::gpu::{Device, GpuError};
use crate::model::{DrawRange, Scene};

pub const FRAME_SET: u32 = 0;
pub const MATERIAL_SET: u32 = 1;

pub struct GpuObject {
    /// One buffer per vertex stream, in location order (0: position, 1: normal).
    pub streams: Vec<Buffer>,
    pub indices: Buffer,
    /// Each range with the descriptor set of its material.
    pub draws: Vec<(DrawRange, vk::DescriptorSet)>,
}

pub struct GpuScene {
    pub objects: Vec<GpuObject>,
    pub frame_set: vk::DescriptorSet,
    frame: Buffer,
    _materials: Option<Buffer>,
    // Last: the sets above are freed with it.
    _pool: DescriptorPool,
}

fn bytes_of<T: bytemuck::Pod>(v: &[T]) -> &[u8] {
    bytemuck::cast_slice(v)
}

impl GpuScene {
    pub fn upload(device: &Device, layout: &PipelineLayout, scene: &Scene) -> Result<Self, GpuError> {
        // Every (object, material) pair that a draw range uses gets one uniform slot.
        let mut slots: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            for r in &o.mesh.ranges {
                let next = slots.len();
                slots.entry((oi, r.material)).or_insert(next);
            }
        }
        let pool = DescriptorPool::new(device, layout, &[(FRAME_SET, 1), (MATERIAL_SET, slots.len() as u32)])?;

        let frame_size = std::mem::size_of::<FrameUniforms>() as u64;
        let frame = Buffer::new(device, "frame uniforms", frame_size, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)?;
        let frame_set = pool.allocate(layout, FRAME_SET)?;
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
        let materials = if slots.is_empty() {
            None
        } else {
            Some(Buffer::device_local(device, "materials", &material_bytes, vk::BufferUsageFlags::UNIFORM_BUFFER)?)
        };
        let mut sets = BTreeMap::new();
        for (&key, &slot) in &slots {
            let set = pool.allocate(layout, MATERIAL_SET)?;
            write_uniform(device, set, 0, materials.as_ref().unwrap(), slot as u64 * stride, size);
            sets.insert(key, set);
        }

        let mut objects = Vec::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            let m = &o.mesh;
            let vertex = vk::BufferUsageFlags::VERTEX_BUFFER;
            let streams = vec![
                Buffer::device_local(device, "positions", bytes_of(&m.positions), vertex)?,
                Buffer::device_local(device, "normals", bytes_of(&m.normals), vertex)?,
            ];
            let indices = Buffer::device_local(device, "indices", bytes_of(&m.indices), vk::BufferUsageFlags::INDEX_BUFFER)?;
            let draws = m.ranges.iter().map(|r| (*r, sets[&(oi, r.material)])).collect();
            objects.push(GpuObject { streams, indices, draws });
        }
        Ok(Self { objects, frame_set, frame, _materials: materials, _pool: pool })
    }

    pub fn set_frame(&mut self, u: &FrameUniforms) -> Result<(), GpuError> {
        self.frame.write(0, bytemuck::bytes_of(u))
    }
}
