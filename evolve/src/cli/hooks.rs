//! What the command leaves to its host. The Rust command parses every
//! subcommand and flag; the training plots (matplotlib) and the Ray executor
//! live in the Python package, so the pip-installed `sos-evolve` gives
//! [`run_cli_with`](super::run_cli_with) hooks that call into Python, and the
//! standalone binary has [`StandaloneHooks`].

use std::path::Path;
use std::process::{Command, Stdio};

use crate::train::ExecutorFactory;

/// Where `train` plays its games (`--executor`, `--address`, `--games-per-task`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ExecutorChoice {
    /// The cores of this machine (`--executor local`, the default).
    Local,
    /// A Ray cluster (`--executor ray`).
    Ray {
        /// `--address`: `auto`, `HOST:PORT`, `ray://...`; None: `RAY_ADDRESS` or a new local Ray.
        address: Option<String>,
        /// `--games-per-task`; None: the executor picks.
        games_per_task: Option<u64>,
    },
}

/// The parts of `sos-evolve` its host provides.
pub trait CliHooks {
    /// Draws the training plots of `run_dir` into `out` (None: `RUN_DIR/plots`),
    /// for `sos-evolve plot` and `train --plot`. Returns the exit code of the
    /// drawing, or why it cannot draw at all.
    fn plot(&self, run_dir: &Path, out: Option<&Path>) -> Result<i32, String>;

    /// Whether [`plot`](Self::plot) can draw, asked before a `train --plot`
    /// run starts, so that a run does not train for an hour and then fail.
    fn check_plot(&self) -> Result<(), String> {
        Ok(())
    }

    /// The executor `train` plays on, made before the run touches its
    /// directory (so a cluster that cannot be reached leaves nothing behind).
    /// `Ok(None)`: the local executor of `--threads` threads.
    fn executor(
        &self,
        choice: &ExecutorChoice,
    ) -> Result<Option<Box<ExecutorFactory<'static>>>, String>;
}

/// The hooks of the standalone `sos-evolve` binary: the plots come from
/// `python3 -m sos_soccer_env.media.plots` (the Python named by
/// `SOS_EVOLVE_PYTHON`, if set) when that Python has the package; the Ray
/// executor only exists in the pip-installed `sos-evolve`.
#[derive(Clone, Copy, Debug, Default)]
pub struct StandaloneHooks;

/// The Python module that draws the plots.
pub const PLOTS_MODULE: &str = "sos_soccer_env.media.plots";

impl StandaloneHooks {
    fn python() -> String {
        std::env::var("SOS_EVOLVE_PYTHON")
            .ok()
            .filter(|p| !p.is_empty())
            .unwrap_or_else(|| "python3".into())
    }
}

impl CliHooks for StandaloneHooks {
    fn plot(&self, run_dir: &Path, out: Option<&Path>) -> Result<i32, String> {
        self.check_plot()?;
        let python = Self::python();
        let mut command = Command::new(&python);
        command.args(["-m", PLOTS_MODULE]).arg(run_dir);
        if let Some(out) = out {
            command.arg("--out").arg(out);
        }
        let status = command
            .status()
            .map_err(|e| format!("cannot run {python} -m {PLOTS_MODULE}: {e}"))?;
        // A signal leaves no code: report it as a failure.
        Ok(status.code().unwrap_or(1))
    }

    fn check_plot(&self) -> Result<(), String> {
        let python = Self::python();
        let probe = Command::new(&python)
            .args(["-c", &format!("import {PLOTS_MODULE}")])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        let why = match probe {
            Ok(status) if status.success() => return Ok(()),
            Ok(_) => format!("{python} cannot import {PLOTS_MODULE}"),
            Err(e) => format!("cannot run {python} ({e})"),
        };
        Err(format!(
            "the plots are drawn by the Python package sos-soccer (matplotlib), and {why}: \
             install it with pip install '.[plots]' in the sos-soccer checkout and run the sos-evolve it puts on PATH, \
             or set SOS_EVOLVE_PYTHON to a Python that has it"
        ))
    }

    fn executor(
        &self,
        choice: &ExecutorChoice,
    ) -> Result<Option<Box<ExecutorFactory<'static>>>, String> {
        match choice {
            ExecutorChoice::Local => Ok(None),
            ExecutorChoice::Ray { .. } => Err(
                "--executor ray needs the pip-installed sos-evolve (pip install '.[ray]' in the sos-soccer checkout), \
                 which hands the games to Ray from Python; this binary plays on this machine only \
                 (leave out --executor)"
                    .into(),
            ),
        }
    }
}
