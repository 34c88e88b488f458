//! SIGINT / SIGTERM: remove the temporary outputs in flight, then exit with the documented code.

use signal_hook::consts::{SIGINT, SIGTERM};

/// Starts the thread that waits for SIGINT and SIGTERM. On either, every temporary output still
/// being written is removed (finished outputs stay) and the process exits with
/// [`crate::exit_code::INTERRUPTED`] or [`crate::exit_code::TERMINATED`].
pub fn install() -> anyhow::Result<()> {
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new().name("georay-signals".into()).spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let removed = georay::io::remove_in_flight_temporaries();
            let (code, name) = match signal {
                SIGTERM => (crate::exit_code::TERMINATED, "terminated"),
                _ => (crate::exit_code::INTERRUPTED, "interrupted"),
            };
            eprintln!("georay: {name}; removed {removed} unfinished output(s)");
            std::process::exit(i32::from(code));
        }
    })?;
    Ok(())
}
