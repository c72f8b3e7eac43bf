//! `ashlar bench`: timings against a baseline measured in the same run. The benchmarks live in
//! `bench/`, one file each.

pub use crate::bench::{run, BenchArgs};
