//! SIGINT and SIGTERM stop a run cleanly: the staging folders of this process are removed (a
//! commit in progress finishes first, see [`crate::output::transaction`]), so the output folder
//! keeps its previous complete run; then the process exits 130 (SIGINT) or 143 (SIGTERM) with
//! one line saying so.

use std::sync::Once;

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
                crate::output::transaction::abandon_all();
                let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                eprintln!(
                    "wmr: interrupted by {name}; nothing of this run was kept, the output keeps its previous run"
                );
                std::process::exit(128 + sig);
            }
        });
    });
}
