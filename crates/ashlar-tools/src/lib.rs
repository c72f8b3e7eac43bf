#![warn(missing_docs)]
//! ashlar's mesh and asset tools, beside the renderer rather than in it: simplification with
//! meshoptimizer, normal baking over a BVH, the dense demo torus, the OBJ writer and the seed's
//! OBJ→JSON converter. The CLI's `simplify`, `bake-normals`, `terrain` and `obj2json` commands
//! and the charts use them; an engine that only draws never builds meshoptimizer or the BVH.

pub mod bake;
pub mod dense_torus;
pub mod obj2json;
pub mod obj_write;
pub mod simplify;

pub use bake::{bake as bake_normals, overlapping_texels, BakeError, BakeOptions, BakeTimes, Baked};
