//! How long work reports how far it is, without the core printing: the
//! command line passes an observer that draws a bar or writes lines.

/// Told about the phases of a long job and each item done (from any
/// worker thread).
pub trait Progress: Sync {
    /// A phase of `total` `unit`s of `what` starts (`"sweep"`, `"runs"`).
    fn begin(&self, what: &'static str, unit: &'static str, total: usize) {
        let _ = (what, unit, total);
    }
    /// One more item of the current phase is done.
    fn tick(&self) {}
    /// The current phase is over.
    fn end(&self) {}
}

/// Reports nothing.
pub struct Silent;

impl Progress for Silent {}
