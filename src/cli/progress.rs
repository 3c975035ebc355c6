//! Progress on standard error: a bar with rate and time left on a terminal, nothing otherwise.

use std::io::IsTerminal;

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
