//! Ctrl-C (SIGINT) and SIGTERM while `train` runs: the first one stops the
//! games (the executor looks at [`STOP`] before every game), checkpoints the
//! last complete generation and ends the run; a second one quits at once. The
//! handlers are the run's only: [`CtrlC::install`] puts them in place and
//! dropping the guard puts back the dispositions that were there before, so a
//! host process that ran `train` (Python through the binding) gets its own
//! Ctrl-C handling back (KeyboardInterrupt) and its own SIGTERM (by default:
//! die at once), and a later `train` in the same process is interruptible
//! again.
//!
//! SIGINT goes through `ctrlc` (its thread prints at once). SIGTERM goes
//! through `signal-hook`'s flags, not ctrlc's `termination` feature: that one
//! takes SIGINT, SIGTERM and SIGHUP into one handler that cannot tell them
//! apart (so no exit code of its own for SIGTERM) and would override
//! `nohup`'s ignored SIGHUP.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, LazyLock, Once};

use super::print::errln;

/// Set by Ctrl-C or SIGTERM while `train` runs.
pub(super) static STOP: LazyLock<Arc<AtomicBool>> = LazyLock::new(Arc::default);
/// Set by SIGTERM while `train` runs (the run then exits with [`SIGTERM_EXIT`]).
pub(super) static TERMINATED: LazyLock<Arc<AtomicBool>> = LazyLock::new(Arc::default);
/// The exit code after a SIGTERM (128 + 15, as a shell reports a process killed by it).
pub(super) const SIGTERM_EXIT: i32 = 143;
static HANDLER: Once = Once::new();

/// The run's Ctrl-C and SIGTERM handlers, in place while this lives.
pub(super) struct CtrlC {
    #[cfg(unix)]
    previous: Option<libc::sigaction>,
    #[cfg(unix)]
    sigterm: Option<sigterm::Installed>,
}

impl CtrlC {
    /// Clears [`STOP`] and makes Ctrl-C and SIGTERM set it until the guard is dropped.
    pub(super) fn install() -> Self {
        STOP.store(false, Ordering::SeqCst);
        TERMINATED.store(false, Ordering::SeqCst);
        #[cfg(unix)]
        let previous = disposition::current(libc::SIGINT);
        let mut first = false;
        HANDLER.call_once(|| {
            first = true;
            let _ = ctrlc::set_handler(|| {
                if STOP.swap(true, Ordering::SeqCst) {
                    errln!("\ninterrupted twice: exiting without a new checkpoint");
                    std::process::exit(130);
                }
                errln!("\ninterrupted: stopping the games, then checkpointing the last complete generation (Ctrl-C again to quit now)");
            });
            #[cfg(unix)]
            disposition::remember_ours(libc::SIGINT);
        });
        #[cfg(unix)]
        if !first {
            // ctrlc installs its OS handler once per process; put it back.
            disposition::reinstall_ours(libc::SIGINT);
        }
        #[cfg(not(unix))]
        let _ = first;
        Self {
            #[cfg(unix)]
            previous,
            #[cfg(unix)]
            sigterm: sigterm::install(),
        }
    }
}

impl Drop for CtrlC {
    fn drop(&mut self) {
        #[cfg(unix)]
        {
            if let Some(previous) = &self.previous {
                disposition::set(libc::SIGINT, previous);
            }
            if let Some(installed) = self.sigterm.take() {
                sigterm::uninstall(installed);
            }
        }
    }
}

/// SIGTERM through signal-hook: a first one sets [`TERMINATED`] and [`STOP`];
/// one that comes when [`STOP`] is already set (a second SIGTERM, or one after
/// Ctrl-C) exits at once with [`SIGTERM_EXIT`].
#[cfg(unix)]
mod sigterm {
    use signal_hook::consts::SIGTERM;
    use signal_hook::flag;
    use signal_hook::SigId;
    use std::sync::Arc;

    use super::{disposition, SIGTERM_EXIT, STOP, TERMINATED};

    pub(super) struct Installed {
        previous: libc::sigaction,
        actions: Vec<SigId>,
    }

    pub(super) fn install() -> Option<Installed> {
        let previous = disposition::current(SIGTERM)?;
        // signal-hook installs its OS handler once per process (a dropped
        // guard put the host's back); put it back before registering.
        disposition::reinstall_ours(SIGTERM);
        // The shutdown goes first: it sees STOP as it was before this signal.
        let actions = [
            flag::register_conditional_shutdown(SIGTERM, SIGTERM_EXIT, Arc::clone(&STOP)),
            flag::register(SIGTERM, Arc::clone(&TERMINATED)),
            flag::register(SIGTERM, Arc::clone(&STOP)),
        ];
        disposition::remember_ours(SIGTERM);
        let actions: Vec<SigId> = actions.into_iter().filter_map(Result::ok).collect();
        Some(Installed { previous, actions })
    }

    pub(super) fn uninstall(installed: Installed) {
        for id in installed.actions {
            signal_hook::low_level::unregister(id);
        }
        disposition::set(SIGTERM, &installed.previous);
    }
}

/// A signal's disposition, read and set with sigaction(2).
#[cfg(unix)]
mod disposition {
    use std::sync::OnceLock;

    /// The dispositions ctrlc (SIGINT: its handler posts to its thread) and
    /// signal-hook (SIGTERM) installed.
    static OURS: [OnceLock<Action>; 2] = [OnceLock::new(), OnceLock::new()];

    fn ours(signal: libc::c_int) -> &'static OnceLock<Action> {
        &OURS[usize::from(signal != libc::SIGINT)]
    }

    /// A `libc::sigaction` is plain data (a handler address, a mask, flags).
    #[derive(Clone, Copy)]
    struct Action(libc::sigaction);
    // SAFETY: the struct holds only integers and function pointers.
    unsafe impl Send for Action {}
    unsafe impl Sync for Action {}

    pub(super) fn current(signal: libc::c_int) -> Option<libc::sigaction> {
        // SAFETY: a null new action only reads the current one into `old`.
        unsafe {
            let mut old: libc::sigaction = std::mem::zeroed();
            (libc::sigaction(signal, std::ptr::null(), &mut old) == 0).then_some(old)
        }
    }

    pub(super) fn set(signal: libc::c_int, action: &libc::sigaction) {
        // SAFETY: `action` was read by sigaction(2) itself, so it is a valid disposition.
        unsafe {
            libc::sigaction(signal, action, std::ptr::null_mut());
        }
    }

    /// Remembers the disposition now in place as ours (the first time only).
    pub(super) fn remember_ours(signal: libc::c_int) {
        if ours(signal).get().is_none() {
            if let Some(now) = current(signal) {
                let _ = ours(signal).set(Action(now));
            }
        }
    }

    pub(super) fn reinstall_ours(signal: libc::c_int) {
        if let Some(Action(now)) = ours(signal).get() {
            set(signal, now);
        }
    }
}
