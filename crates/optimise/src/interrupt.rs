//! SIGINT/SIGTERM during a search (issue #17, item 3: a generation of 100,000 particles
//! took ~90 s to honour SIGTERM, as argmin only looks for Ctrl-C between generations).
//!
//! [`install`] sets a process-wide handler (through the `ctrlc` crate, before argmin sets
//! its own, which then stands aside) that raises a flag; [`WalkProblem`]'s cost function
//! refuses every evaluation once the flag is up, so the running generation ends within one
//! evaluation per thread and the search resumes from the last generation's checkpoint.
//!
//! [`WalkProblem`]: crate::WalkProblem

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

static REQUESTED: AtomicBool = AtomicBool::new(false);
static OURS: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();

/// The message of the cost-function error raised after an interrupt.
pub const MESSAGE: &str = "interrupted (SIGINT/SIGTERM)";

/// Installs the handler once per process; `true` if it is ours (`false` if another
/// handler was set first, e.g. by an argmin executor that ran earlier in this process,
/// which then stops the search between generations instead).
pub fn install() -> bool {
    INSTALL.call_once(|| {
        let ok = ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst)).is_ok();
        OURS.store(ok, Ordering::SeqCst);
    });
    OURS.load(Ordering::SeqCst)
}

/// Whether SIGINT or SIGTERM arrived since the last [`reset`].
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Lowers the flag (at the start of a search).
pub fn reset() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Raises the flag as the handler does (for tests and embedding programs).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}
