//! The render layer's errors, with their facts as fields: what a scene asks that cannot be
//! drawn, and the arguments of the noise and texture computations that are out of range. The
//! Vulkan layer's own are [`crate::GpuError`]; loading's are [`crate::asset::AssetError`].

use crate::model::SubdivideError;

/// What the renderer refuses, before or while it uploads and draws.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The scene has no objects and no skybox.
    #[error("the scene draws nothing: no objects and no skybox")]
    NothingToDraw,
    /// An object looks up the scene's environment, and the scene has none.
    #[error("`{object}` looks up an environment, but the scene has no [environment]")]
    NoEnvironment {
        /// The object.
        object: String,
    },
    /// An environment reached the upload without being decoded.
    #[error("{what}: the environment was not decoded")]
    EnvironmentNotDecoded {
        /// The environment's source.
        what: String,
    },
    /// A cube face larger than the device allows.
    #[error("{what}: a face of {size}² exceeds this device's maxImageDimensionCube of {max}")]
    CubeFaceTooLarge {
        /// The environment's source.
        what: String,
        /// The face's side.
        size: u32,
        /// `maxImageDimensionCube`.
        max: u32,
    },
    /// A noise grid the noise functions cannot compute.
    #[error(transparent)]
    NoiseGrid(#[from] crate::model::NoiseGridError),
    /// MikkTSpace could not make an object's tangents.
    #[error("`{object}`: MikkTSpace: {message}")]
    Tangents {
        /// The object.
        object: String,
        /// MikkTSpace's complaint.
        message: String,
    },
    /// Subdividing an object for displacement (the fallback of adaptive tessellation) failed.
    #[error("`{object}`: {source}")]
    Subdivide {
        /// The object.
        object: String,
        /// Why.
        source: SubdivideError,
    },
    /// A texture's given mip levels or layers that do not fit it.
    #[error("{what}: {problem}")]
    TextureLevels {
        /// The texture (its file, or its label).
        what: String,
        /// What does not fit.
        problem: String,
    },
    /// A procedural solid texture asked for the volume only a baked one has.
    #[error("{name}: a procedural solid texture has no volume")]
    NoVolume {
        /// The texture's name.
        name: String,
    },
}
