//! `ashlar chart`: speed against accuracy for every method, each family measured against an
//! independent reference. The families and their plots live in `chart/`, one file each.

pub use crate::chart::{run, ChartArgs};
