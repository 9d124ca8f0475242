//! Long calls that Ctrl-C can interrupt: the library's work runs on a worker thread while the
//! calling Python thread, without the GIL, waits for it and looks for signals every
//! [`POLL`]. A signal (Ctrl-C: `KeyboardInterrupt`) raises in the caller at once, and the
//! worker is told to stop: the library's progress callbacks (`optimize`, `sweep`) call
//! [`Cancel::check`], which leaves the computation at its next report; a call without progress
//! reports (`design`, `ftl`, `hysteresis`) finishes on its thread and its result is dropped.

use std::panic::resume_unwind;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::errors::{guard, Failure};

/// How often the waiting Python thread runs the signal handlers.
pub const POLL: Duration = Duration::from_millis(20);

/// Stack of the worker thread: that of a main thread, so that the library sees the same
/// room as when it is called from the Python thread.
const STACK_BYTES: usize = 8 << 20;

/// Set when the caller has gone (a signal handler raised): the worker's result is no longer
/// wanted.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

/// What [`Cancel::check`] unwinds with. `resume_unwind` runs no panic hook, so nothing is
/// printed; [`guard`] on the worker thread catches it.
struct Cancelled;

impl Cancel {
    /// Whether the caller has gone.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// For the library's progress callbacks: leaves the computation (by unwinding to the
    /// worker thread's [`guard`]) once the caller has gone; does nothing otherwise.
    pub fn check(&self) {
        if self.is_set() {
            resume_unwind(Box::new(Cancelled));
        }
    }
}

/// Runs `work` on a worker thread and waits for it without the GIL, running Python's signal
/// handlers every [`POLL`]: an exception they raise (`KeyboardInterrupt` for Ctrl-C) is
/// returned at once and the worker is cancelled ([`Cancel`]). A panic in `work` (a bug)
/// becomes a `RuntimeError`, as everywhere in the package.
pub fn run<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&Cancel) -> Result<T, Failure> + Send + 'static,
) -> PyResult<T> {
    let cancel = Cancel::default();
    let (tx, rx) = sync_channel(1);
    let theirs = cancel.clone();
    let worker = std::thread::Builder::new()
        .name("cannula-worker".into())
        .stack_size(STACK_BYTES)
        .spawn(move || {
            // The receiver is gone when the caller was interrupted: the result is dropped.
            let _ = tx.send(guard(|| work(&theirs)));
        })
        .map_err(|e| Failure::Internal(format!("cannot start a worker thread: {e}")))?;
    let mut rx = rx;
    loop {
        // The receiver goes to the GIL-free closure and back (it is Send, not Sync).
        let (back, received) = py.detach(move || {
            let r = rx.recv_timeout(POLL);
            (rx, r)
        });
        rx = back;
        match received {
            Ok(result) => {
                let _ = worker.join();
                return Ok(result?);
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(signal) = py.check_signals() {
                    cancel.set();
                    return Err(signal);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                let _ = worker.join();
                return Err(
                    Failure::Internal("the worker thread ended without a result".into()).into(),
                );
            }
        }
    }
}
