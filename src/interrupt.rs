//! Ctrl-C for commands that must close files properly (recordings): [`install`] makes SIGINT
//! set a flag instead of killing the process; loops poll [`requested`] and stop cleanly.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// Catch Ctrl-C from now on (once per process; later calls are no-ops).
pub fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
    });
}

/// Whether Ctrl-C was pressed since [`install`].
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// The flag itself (for loops that take an `&AtomicBool`).
pub fn flag() -> &'static AtomicBool {
    &STOP
}
