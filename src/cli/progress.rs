//! Progress on standard error: a bar with rate and time left on a terminal; without one (CI, a
//! pipe, a log file) a plain line at a steady interval — so long work always shows itself.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Seconds between progress lines when standard error is not a terminal (the environment
/// variable `CANNULA_PROGRESS_SECS` overrides it).
pub const LINE_EVERY_SECS: f64 = 10.0;

/// A bar of `len` units drawn with indicatif `template` on a terminal (hidden otherwise).
pub fn bar(template: &str, len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if std::io::stderr().is_terminal() {
        if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
            bar.set_style(style);
        }
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

/// Plain progress lines (`what: 5 of 21 steps, 12 s elapsed, about 38 s left, 1 snap`) every
/// [`LINE_EVERY_SECS`] when standard error is not a terminal; silent on a terminal (the bar is
/// drawn there).
pub struct Lines<'a> {
    what: &'a str,
    every: Option<Duration>,
    started: Instant,
    last: Mutex<Instant>,
}

impl<'a> Lines<'a> {
    /// Lines for work called `what` (e.g. "solve", "sample").
    pub fn new(what: &'a str) -> Lines<'a> {
        let secs = std::env::var("CANNULA_PROGRESS_SECS").ok().and_then(|v| v.parse::<f64>().ok());
        let secs = secs.filter(|s| s.is_finite() && *s >= 0.0).unwrap_or(LINE_EVERY_SECS);
        let every = (!std::io::stderr().is_terminal()).then(|| Duration::from_secs_f64(secs));
        let now = Instant::now();
        Lines { what, every, started: now, last: Mutex::new(now) }
    }

    /// Reports `done` of `total` `unit` (and `extra`, if not empty) if the interval has passed.
    pub fn tick(&self, done: u64, total: u64, unit: &str, extra: &str) {
        let Some(every) = self.every else { return };
        let Ok(mut last) = self.last.lock() else { return };
        if last.elapsed() < every || total == 0 {
            return;
        }
        *last = Instant::now();
        let elapsed = self.started.elapsed().as_secs_f64();
        let left = if done > 0 {
            format!(", about {:.0} s left", elapsed * (total - done.min(total)) as f64 / done as f64)
        } else {
            String::new()
        };
        let extra = if extra.is_empty() { String::new() } else { format!(", {extra}") };
        eprintln!("{}: {done} of {total} {unit}, {elapsed:.0} s elapsed{left}{extra}", self.what);
    }
}
