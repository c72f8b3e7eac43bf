//! One file per subcommand: its arguments and what it runs.

pub mod bake_normals;
pub mod bench;
pub mod chart;
pub mod cubemap;
pub mod diff;
pub mod info;
pub mod noise;
pub mod obj2json;
pub mod render;
pub mod simplify;
pub mod terrain;

#[derive(clap::Args, Clone)]
pub struct DeviceArgs {
    /// Vulkan device: an index from `ashlar info`, or a name substring [env: ASHLAR_DEVICE]
    #[arg(long, value_name = "INDEX|NAME")]
    pub device: Option<String>,
}

