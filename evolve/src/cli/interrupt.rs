//! Ctrl-C while `train` runs: the first one finishes the generation and writes
//! a checkpoint, a second one quits at once. The handler is the run's only:
//! [`CtrlC::install`] puts it in place and dropping the guard puts back the
//! handler that was there before, so a host process that ran `train` (Python
//! through the binding) gets its own Ctrl-C handling back (KeyboardInterrupt),
//! and a later `train` in the same process is interruptible again.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use super::print::errln;

/// Set by Ctrl-C while `train` runs.
pub(super) static STOP: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// The run's Ctrl-C handler, in place while this lives.
pub(super) struct CtrlC {
    #[cfg(unix)]
    previous: Option<libc::sigaction>,
}

impl CtrlC {
    /// Clears [`STOP`] and makes Ctrl-C set it until the guard is dropped.
    pub(super) fn install() -> Self {
        STOP.store(false, Ordering::SeqCst);
        #[cfg(unix)]
        let previous = sigint::current();
        let mut first = false;
        HANDLER.call_once(|| {
            first = true;
            let _ = ctrlc::set_handler(|| {
                if STOP.swap(true, Ordering::SeqCst) {
                    errln!("\ninterrupted twice: exiting without a new checkpoint");
                    std::process::exit(130);
                }
                errln!("\ninterrupted: finishing this generation, then writing a checkpoint (Ctrl-C again to quit now)");
            });
            #[cfg(unix)]
            sigint::remember_ours();
        });
        #[cfg(unix)]
        if !first {
            // ctrlc installs its OS handler once per process; put it back.
            sigint::reinstall_ours();
        }
        #[cfg(not(unix))]
        let _ = first;
        Self {
            #[cfg(unix)]
            previous,
        }
    }
}

impl Drop for CtrlC {
    fn drop(&mut self) {
        #[cfg(unix)]
        if let Some(previous) = &self.previous {
            sigint::set(previous);
        }
    }
}

/// The SIGINT disposition, read and set with sigaction(2).
#[cfg(unix)]
mod sigint {
    use std::sync::OnceLock;

    /// The disposition ctrlc installed (its handler posts to its thread).
    static OURS: OnceLock<Action> = OnceLock::new();

    /// A `libc::sigaction` is plain data (a handler address, a mask, flags).
    #[derive(Clone, Copy)]
    struct Action(libc::sigaction);
    // SAFETY: the struct holds only integers and function pointers.
    unsafe impl Send for Action {}
    unsafe impl Sync for Action {}

    pub(super) fn current() -> Option<libc::sigaction> {
        // SAFETY: a null new action only reads the current one into `old`.
        unsafe {
            let mut old: libc::sigaction = std::mem::zeroed();
            (libc::sigaction(libc::SIGINT, std::ptr::null(), &mut old) == 0).then_some(old)
        }
    }

    pub(super) fn set(action: &libc::sigaction) {
        // SAFETY: `action` was read by sigaction(2) itself, so it is a valid disposition.
        unsafe {
            libc::sigaction(libc::SIGINT, action, std::ptr::null_mut());
        }
    }

    pub(super) fn remember_ours() {
        if let Some(ours) = current() {
            let _ = OURS.set(Action(ours));
        }
    }

    pub(super) fn reinstall_ours() {
        if let Some(Action(ours)) = OURS.get() {
            set(ours);
        }
    }
}
