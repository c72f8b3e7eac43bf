//! Layer 3: the CPU model of a scene.

pub mod camera;
pub mod material;
pub mod mesh;
pub mod normals;
pub mod primitives;
pub mod sampler;
pub mod scene;
pub mod scene_file;
pub mod texture;
pub mod transform;
pub mod triangulate;

pub use camera::Camera;
pub use material::Material;
pub use mesh::{Bounds, DrawRange, GroupRange, Mesh};
pub use scene::{Light, Scene};
