//! The library's tests, one binary: rendering on lavapipe under validation, goldens, loaders,
//! stability cases. Tests that run the `ashlar` binary are in `tests/cli/` (the CLI crate's).

#[path = "../common/mod.rs"]
mod common;

mod embed;
mod environment;
mod examples;
mod images;
mod material_maps;
mod meshes;
mod mips;
mod mutation;
mod noise;
mod noise_texture;
mod obj_loader;
mod render_golden;
mod scene_file;
mod stability;
mod stability_noise;
mod stability_solid;
mod texturing;
mod transforms;
mod validation;
