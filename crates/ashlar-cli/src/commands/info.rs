//! `ashlar info`: the Vulkan devices, with the limits and format support ashlar uses.

use super::DeviceArgs;
use crate::Result;

/// Prints the report of every device (or the one `--device` picks).
pub fn run(args: DeviceArgs) -> Result<()> {
    let device = args.device.or_else(|| std::env::var("ASHLAR_DEVICE").ok());
    let report = ashlar::Context::list_devices(device.as_deref())?;
    print!("{report}");
    Ok(())
}
