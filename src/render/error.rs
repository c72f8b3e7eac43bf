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
    NoiseGrid(#[from] NoiseGridError),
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

/// A noise grid out of range, naming the parameter.
#[derive(Debug, thiserror::Error)]
pub enum NoiseGridError {
    /// The noise's own parameters (octaves, period, …; `model::noise::Noise::check`).
    #[error("{0}")]
    Noise(String),
    /// A side of zero.
    #[error("`size` must be at least 1 in every axis, got {}", grid(.size))]
    EmptySize {
        /// The grid.
        size: [u32; 3],
    },
    /// More samples than the noise functions compute.
    #[error("`size` {} is {total} samples, above the limit of 4096³ = {limit}", grid(.size))]
    TooManySamples {
        /// The grid.
        size: [u32; 3],
        /// Its samples.
        total: u64,
        /// The limit.
        limit: u64,
    },
    /// A NaN or infinite origin.
    #[error("`origin` must be finite, got {origin:?}")]
    Origin {
        /// The origin given.
        origin: [f64; 3],
    },
    /// A NaN or infinite scale.
    #[error("`scale` must be finite, got {scale}")]
    Scale {
        /// The scale given.
        scale: f64,
    },
    /// The grid's f32s could not be allocated.
    #[error("`size` {}: {bytes} bytes cannot be allocated", grid(.size))]
    Allocation {
        /// The grid.
        size: [u32; 3],
        /// The bytes asked for.
        bytes: u64,
    },
    /// Rows asked of a grid that are not all in it (or not whole rows).
    #[error("noise rows {first_row}.. of {samples} samples: out of the {} grid", grid(.size))]
    RowsOutside {
        /// The first row.
        first_row: u64,
        /// The samples asked for.
        samples: u64,
        /// The grid.
        size: [u32; 3],
    },
    /// Rows asked of a GPU band that exceed it or the grid.
    #[error("noise rows {first_row}..{end} of a {} grid, bands of {band}", grid(.size))]
    RowsPastBand {
        /// The first row.
        first_row: u64,
        /// One past the last.
        end: u64,
        /// The grid.
        size: [u32; 3],
        /// Rows a band holds.
        band: u64,
    },
}

/// A grid as `WxHxD`, the way the noise functions' messages name it.
fn grid(size: &[u32; 3]) -> String {
    super::noise::show(*size)
}
