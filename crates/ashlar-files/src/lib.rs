#![warn(missing_docs)]
//! The file rules every ashlar crate follows: inputs are opened as regular files only, outputs
//! are one transaction of temporary files renamed into place, no output may be an input, and
//! every size is checked against a host memory budget before anything is allocated.
//!
//! The renderer (`ashlar`), the image comparison (`ashlar-diff`) and the CLI share these, so
//! there is one policy, not one per tool. Standard library only (and `libc` on Unix).

mod atomic;
pub mod budget;
mod open;
mod outputs;

pub use atomic::write_atomic;
pub use budget::{BudgetError, MemoryBudget};
pub use open::{open_regular, unreadable};
pub use outputs::{same_file, OutputError, Outputs};
