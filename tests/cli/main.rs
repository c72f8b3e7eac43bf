//! The command line's tests, one binary (the `ashlar-cli` crate's, so `CARGO_BIN_EXE_ashlar`
//! is the binary under test): subcommands, outputs, benches and charts, and the library tests
//! that also run the binary.

#[path = "../common/mod.rs"]
mod common;

mod bake;
mod batch;
mod bench_bake;
mod bench_noise;
mod bench_terrain;
mod bounds;
mod browser;
mod chart;
mod cli;
mod cubemap_cli;
mod diff;
mod diff_reference;
mod displacement;
mod mutation_cli;
mod noise_cli;
mod normal_maps;
mod normals;
mod outputs;
mod simplify;
mod solid;
mod stability_bake;
mod tangents_cli;
mod terrain;
mod terrain_cli;
