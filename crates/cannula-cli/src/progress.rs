//! A progress bar on standard error for long commands (`reproduce`, `sweep`).
//!
//! It is drawn only when both standard output and standard error are terminals and `--quiet`
//! is not given, so output piped to a file or read by a script (and the test suite) stays clean.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar, possibly hidden.
pub struct Progress {
    bar: ProgressBar,
    high: AtomicUsize,
}

impl Progress {
    /// A bar counting `what` (e.g. `deployments`), visible unless `quiet` or not on a terminal.
    pub fn new(what: &str, quiet: bool) -> Self {
        let visible = !quiet && std::io::stdout().is_terminal() && std::io::stderr().is_terminal();
        let bar = if visible {
            ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr())
        } else {
            ProgressBar::hidden()
        };
        let style = ProgressStyle::with_template(&format!(
            "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {what} ({{eta}} left)"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        Progress {
            bar,
            high: AtomicUsize::new(0),
        }
    }

    /// Reports `done` of `total` (from any thread; the bar never goes back).
    pub fn update(&self, done: usize, total: usize) {
        self.bar.set_length(total as u64);
        let high = self.high.fetch_max(done, Ordering::Relaxed).max(done);
        self.bar.set_position(high as u64);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
