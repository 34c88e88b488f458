//! The documented exit codes of `georay` (README "Exit codes" lists the same).

use std::process::ExitCode;

/// Success.
pub const OK: u8 = 0;
/// A failure that is not the input's fault: I/O, no GPU adapter, a GPU error.
pub const FAILURE: u8 = 1;
/// Bad command line (clap's own code for usage errors).
#[allow(dead_code, reason = "clap exits with it itself; listed so the table is whole")]
pub const USAGE: u8 = 2;
/// Bad input: a malformed, unsupported or inconsistent file or option value, or an output that
/// would overwrite an input.
pub const BAD_INPUT: u8 = 3;
/// The command ran but produced nothing usable (ICP did not converge, no point colored).
pub const NOTHING_PRODUCED: u8 = 4;
/// QC ran and wrote its report, and a check failed its tolerance (`georay qc` on check points).
pub const QC_FAILED: u8 = 5;
/// Interrupted by SIGINT (128 + 2); temporary outputs were removed.
pub const INTERRUPTED: u8 = 130;
/// Terminated by SIGTERM (128 + 15); temporary outputs were removed.
pub const TERMINATED: u8 = 143;

/// An error that carries its own exit code (the commands return it through anyhow).
#[derive(Debug)]
pub struct Exit {
    pub code: u8,
    pub message: String,
}

impl std::fmt::Display for Exit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Exit {}

/// The exit code of a failed command: an [`Exit`] in the chain says it; a georay error about the
/// input (format, configuration, unsupported, invalid value, time range) is [`BAD_INPUT`];
/// anything else is [`FAILURE`].
pub fn of_error(e: &anyhow::Error) -> ExitCode {
    for cause in e.chain() {
        if let Some(exit) = cause.downcast_ref::<Exit>() {
            return ExitCode::from(exit.code);
        }
        if let Some(g) = cause.downcast_ref::<georay::Error>() {
            use georay::Error as E;
            let bad_input = matches!(
                g,
                E::Format { .. }
                    | E::Unsupported { .. }
                    | E::Config { .. }
                    | E::Output { .. }
                    | E::TimeOutOfRange { .. }
                    | E::Degenerate(_)
                    | E::InvalidInput(_)
            );
            return ExitCode::from(if bad_input { BAD_INPUT } else { FAILURE });
        }
    }
    ExitCode::from(FAILURE)
}
