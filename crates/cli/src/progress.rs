//! Progress bars on stderr (indicatif): they count what the user thinks in (cases, set-ups,
//! milliseconds of simulated time) and show an ETA from the mean rate since the start.
//!
//! indicatif's own `{eta}` follows the recent rate, which swings wildly in the first
//! moments of a run (a bar over 150 ms of simulated time showed "eta 89s" for a run of
//! 0.15 s of wall time). `{eta_mean}` is elapsed x remaining / done instead, and `-` until
//! enough work is done to say.

use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// No ETA before this share of the work (after the already-done part) is done...
const MIN_FRACTION: f64 = 0.02;
/// ...or before this much wall time has passed.
const MIN_ELAPSED: Duration = Duration::from_millis(500);

/// The ETA text: remaining work at the mean rate since the start, `-` when too early.
/// `base` is the position the run started from (work done before, e.g. cases kept from an
/// earlier run), which does not count in the rate.
pub fn eta_text(elapsed: Duration, pos: u64, len: u64, base: u64) -> String {
    let todo = len.saturating_sub(base);
    let done = pos.saturating_sub(base);
    if pos >= len {
        return "0s".into();
    }
    if todo == 0 || elapsed < MIN_ELAPSED || (done as f64) < MIN_FRACTION * todo as f64 || done == 0 {
        return "-".into();
    }
    let secs = elapsed.as_secs_f64() * (len - pos) as f64 / done as f64;
    human(secs)
}

/// Seconds as `42s`, `3m 05s` or `2h 07m`.
fn human(secs: f64) -> String {
    let s = secs.round() as u64;
    match s {
        0..=59 => format!("{s}s"),
        60..=3599 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, s % 3600 / 60),
    }
}

/// A style from `template`, which may use `{eta_mean}` (see [`eta_text`]).
pub fn style(template: &str, base: u64) -> ProgressStyle {
    let eta = move |s: &ProgressState, w: &mut dyn std::fmt::Write| {
        let _ = w.write_str(&eta_text(s.elapsed(), s.pos(), s.len().unwrap_or(0), base));
    };
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key("eta_mean", eta)
}

/// A bar over `n` items named `unit` (`cases`, `set-ups`), or `None` with `--json` or
/// when stderr is not a terminal.
pub fn count_bar(json: bool, n: usize, unit: &str) -> Option<ProgressBar> {
    if json || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(n as u64);
    b.set_style(style(
        &format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{elapsed_precise}}  eta {{eta_mean}} {{msg}}"),
        0,
    ));
    Some(b)
}

/// A bar over the simulated time `t_end_s`, counted in milliseconds; `None` as [`count_bar`].
pub fn sim_time_bar(json: bool, t_end_s: f64) -> Option<ProgressBar> {
    if json || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(sim_ms(t_end_s).max(1));
    b.set_style(style("{bar:40} {pos}/{len} ms simulated  {elapsed_precise}  eta {eta_mean}", 0));
    Some(b)
}

/// Simulated time `t_s` as whole milliseconds of a [`sim_time_bar`].
pub fn sim_ms(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e3).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_eta_until_enough_is_done() {
        assert_eq!(eta_text(Duration::from_millis(100), 50, 100, 0), "-", "too early");
        assert_eq!(eta_text(Duration::from_secs(10), 1, 100, 0), "-", "under 2 %");
        assert_eq!(eta_text(Duration::from_secs(10), 0, 100, 0), "-");
    }

    #[test]
    fn eta_is_the_mean_rate_over_the_rest() {
        // 150 ms of simulated time, 30 done in 1 s: 120 more at 30 per second
        assert_eq!(eta_text(Duration::from_secs(1), 30, 150, 0), "4s");
        assert_eq!(eta_text(Duration::from_secs(60), 10, 40, 0), "3m 00s");
        assert_eq!(eta_text(Duration::from_secs(3600), 10, 30, 0), "2h 00m");
        assert_eq!(eta_text(Duration::from_secs(5), 150, 150, 0), "0s");
    }

    #[test]
    fn work_done_before_the_run_does_not_count_in_the_rate() {
        // 30 of 40 cases kept, 5 computed in 10 s: 5 more take 10 s
        assert_eq!(eta_text(Duration::from_secs(10), 35, 40, 30), "10s");
        assert_eq!(eta_text(Duration::from_secs(10), 30, 40, 30), "-");
    }

    #[test]
    fn simulated_milliseconds() {
        assert_eq!(sim_ms(0.15), 150);
        assert_eq!(sim_ms(-1.0), 0);
        assert_eq!(sim_ms(0.0004), 0);
    }
}
