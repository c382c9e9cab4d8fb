//! SIGINT and SIGTERM stop a run cleanly: the handler marks the process interrupted, the frame
//! writers stop taking frames, and the command returns [`Error::Interrupted`] instead of
//! committing, so the dropped transaction removes its staging folder and the output folder
//! keeps its previous complete run; `main` exits 130 (SIGINT) or 143 (SIGTERM) with one line
//! saying so. Should the command not return within a few seconds (a long simulation step), the
//! handler removes the staging folders itself and exits.

use std::sync::Once;
use std::time::Duration;

use crate::Error;
use crate::output::transaction;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Installs the handler once per process (for the commands that write runs).
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let Ok(mut signals) = Signals::new([SIGINT, SIGTERM]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                transaction::interrupt(sig);
                std::thread::sleep(Duration::from_secs(10));
                transaction::abandon_all();
                eprintln!("error: {}", Error::Interrupted(sig));
                std::process::exit(128 + sig);
            }
        });
    });
}

/// The error to return once the process was interrupted.
pub fn check() -> Result<(), Error> {
    match transaction::interrupted() {
        Some(sig) => Err(Error::Interrupted(sig)),
        None => Ok(()),
    }
}

/// The name of a signal the handler catches.
pub fn signal_name(sig: i32) -> &'static str {
    match sig {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}
