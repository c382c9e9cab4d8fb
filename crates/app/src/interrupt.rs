//! SIGINT and SIGTERM stop a run cleanly: the handler marks the process interrupted, the frame
//! writers stop taking frames, and the command returns [`Error::Interrupted`] instead of
//! committing, so the dropped transaction removes its staging folder and the output folder
//! keeps its previous complete run; `main` exits 130 (SIGINT) or 143 (SIGTERM) with one line
//! saying so. Should the command not return within a few seconds (a long simulation step, a
//! long comparison), the handler removes the staging and scratch folders itself and exits; a
//! second signal makes it do so at once.
//!
//! Every command that writes installs the handler, and installing it also removes the scratch
//! folders that killed wmr processes left in the temporary folder
//! ([`wmr_output::output::leftovers::sweep_temp`]).

use std::sync::Once;
use std::time::Duration;

use crate::Error;
use wmr_output::output::transaction;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// How long the handler waits for the command to stop on its own.
const GRACE: Duration = Duration::from_secs(10);

/// Installs the handler once per process (for the commands that write), and removes what
/// killed wmr processes left in the temporary folder.
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        wmr_output::output::leftovers::sweep_temp();
        let Ok(mut signals) = Signals::new([SIGINT, SIGTERM]) else {
            return;
        };
        std::thread::spawn(move || {
            let mut pending = signals.forever();
            let Some(sig) = pending.next() else {
                return;
            };
            transaction::interrupt(sig);
            // The command has a while to stop on its own; a second signal ends the wait.
            std::thread::spawn(move || {
                std::thread::sleep(GRACE);
                give_up(sig);
            });
            if pending.next().is_some() {
                give_up(sig);
            }
        });
    });
}

/// Removes what this process was writing and exits for `sig` (once, whichever thread comes).
fn give_up(sig: i32) {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        transaction::abandon_all();
        eprintln!("error: {}", Error::Interrupted(sig));
        std::process::exit(128 + sig);
    });
}

/// The error to return once the process was interrupted.
pub fn check() -> Result<(), Error> {
    match transaction::interrupted() {
        Some(sig) => Err(Error::Interrupted(sig)),
        None => Ok(()),
    }
}
