//! The progress bar of `matrix` and `sweep` on stderr: cases done of total, cases running,
//! elapsed time and ETA (indicatif; drawn only when stderr is a terminal, never with --json).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Cases done of total, cases running, elapsed time and the ETA from the mean rate of the
/// cases computed in this run (`base` = cases kept from an earlier run).
fn style(base: u64) -> ProgressStyle {
    crate::progress::style(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} cases done, {msg} ETA {eta_mean}",
        base,
    )
}
use occupant_study::execute::Progress;
use std::sync::atomic::{AtomicUsize, Ordering};

pub struct Bar {
    bar: ProgressBar,
    running: AtomicUsize,
}

impl Bar {
    pub fn new(visible: bool) -> Bar {
        let bar = if visible {
            ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr())
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(style(0));
        Bar { bar, running: AtomicUsize::new(0) }
    }
    fn msg(&self) {
        self.bar.set_message(format!("{} running,", self.running.load(Ordering::SeqCst)));
    }
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for Bar {
    fn total(&self, total: usize, reused: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(reused as u64);
        // the cases kept from an earlier run took no time now: not in the rate
        self.bar.set_style(style(reused as u64));
        self.bar.reset_elapsed();
        self.msg();
    }
    fn started(&self, _id: &str) {
        self.running.fetch_add(1, Ordering::SeqCst);
        self.msg();
    }
    fn finished(&self, _id: &str) {
        self.running.fetch_sub(1, Ordering::SeqCst);
        self.bar.inc(1);
        self.msg();
    }
}
