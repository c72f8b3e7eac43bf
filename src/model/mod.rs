//! Layer 3: the CPU model of a scene: meshes, materials, texture units and samplers, placed
//! objects, camera, lights and the environment (cube map).

mod camera;
pub mod cubemap;
pub mod environment;
mod material;
mod mesh;
mod normals;
pub mod primitives;
mod sampler;
mod scene;
pub(crate) mod scene_file;
mod texture;
mod transform;
mod triangulate;

pub use camera::Camera;
pub use environment::{test_pattern, EnvMode, Environment, EnvironmentImage, EnvironmentSource, MaterialEnvironment, ObjectEnvironment};
pub use material::Material;
pub use mesh::{Bounds, DrawRange, GroupRange, Mesh};
pub use sampler::{MagFilter, MinFilter, SamplerDesc, Wrap, MIN_FILTERS};
pub use scene::{load_mesh, CameraSpec, Light, Object, Output, Scene, DEFAULT_AMBIENT, DEFAULT_FOV_Y};
pub use scene_file::MAX_SIZE;
pub use texture::{checkerboard, load_source, ColorSpace, Combine, Texture, TextureSource, TextureUnit};
pub use transform::{Rotation, Transform};
pub use triangulate::{triangulate, Triangulation};
