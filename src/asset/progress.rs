//! Progress of long CPU work (noise fields, large grids), reported to whoever asked: the CLI
//! draws it with indicatif on a terminal; a host may forward it to its own UI. Nothing is
//! reported when no one asked, and reporting never changes a result.

use std::fmt;
use std::sync::Arc;

/// A progress callback: (what, done, total), called from any thread, `done` rising to `total`.
#[derive(Clone, Default)]
pub struct Progress(Option<Arc<dyn Fn(&str, u64, u64) + Send + Sync>>);

impl Progress {
    /// Reports through `f`.
    pub fn new(f: impl Fn(&str, u64, u64) + Send + Sync + 'static) -> Self {
        Self(Some(Arc::new(f)))
    }

    /// No reports.
    pub fn none() -> Self {
        Self(None)
    }

    /// Whether anyone listens (so callers can skip counting).
    pub fn is_some(&self) -> bool {
        self.0.is_some()
    }

    /// Says that `done` of `total` units of `what` are finished.
    pub fn report(&self, what: &str, done: u64, total: u64) {
        if let Some(f) = &self.0 {
            f(what, done, total);
        }
    }
}

impl fmt::Debug for Progress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() { "Progress(reporting)" } else { "Progress(none)" })
    }
}
