//! Progress display: a spinner on a terminal, nothing in pipes or with --json.

use std::io::IsTerminal;

/// A spinner when `enabled` and stderr is a terminal; otherwise a hidden bar.
pub fn spinner(enabled: bool) -> indicatif::ProgressBar {
    if !enabled || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// A progress bar (points done / total) when `enabled` and stderr is a terminal.
pub fn bar(enabled: bool) -> indicatif::ProgressBar {
    if !enabled || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} points ({per_sec}, eta {eta})") {
        bar.set_style(style);
    }
    bar
}
