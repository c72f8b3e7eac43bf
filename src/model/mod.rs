//! Layer 3: the CPU model of a scene: meshes, materials, texture units and samplers, placed
//! objects, camera, lights and the environment (cube map).

pub mod bump_map;
mod camera;
pub mod displacement;
pub mod cubemap;
pub mod dense_torus;
pub mod environment;
mod material;
pub mod material_maps;
mod mesh;
pub mod normal_map;
mod normals;
pub mod noise;
pub mod obj_write;
pub mod primitives;
mod sampler;
mod scene;
pub mod simplify;
pub mod solid;
pub(crate) mod scene_file;
pub mod subdivide;
pub mod tangent_frame;
pub mod tangents;
pub mod terrain;
pub mod terrain_lod;
pub(crate) mod texture;
mod transform;
mod triangulate;

pub use bump_map::{BumpMap, BumpMethod};
pub use camera::Camera;
pub use displacement::{Displacement, Subdivision};
pub use environment::{test_pattern, EnvMode, Environment, EnvironmentImage, EnvironmentSource, MaterialEnvironment, ObjectEnvironment};
pub use material::Material;
pub use material_maps::{AlphaMode, Channel, UnitRole};
pub use normal_map::{NormalMap, NormalSpace};
pub use mesh::{Bounds, DrawRange, GroupRange, Mesh};
pub use normals::{NormalMode, DEFAULT_CREASE_ANGLE};
pub use sampler::{MagFilter, MinFilter, SamplerDesc, Wrap, MIN_FILTERS};
pub use scene::{load_mesh, load_mesh_with, CameraSpec, Framing, Light, Object, Output, Scene, DEFAULT_AMBIENT, DEFAULT_FOV_Y, MAX_LIGHTS, MAX_UNITS};
pub use scene_file::MAX_SIZE;
pub use solid::{SolidFrame, SolidPattern, SolidStorage, SolidTexture, VolumeFormat};
pub use subdivide::{subdivide, subdivided_triangles, SubdivideError};
pub use tangents::{mikktspace, seed_tangents, MikkMesh, SeedTangents, TangentMethod, UV_DEGENERACY};
pub use texture::{checkerboard, load_source, noise_extent, noise_texels, ColorSpace, Combine, Texture, TextureSource, TextureUnit};
pub use transform::{Rotation, Transform};
pub use triangulate::{triangulate, Triangulation};
