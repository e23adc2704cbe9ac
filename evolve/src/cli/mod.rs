//! The `sos-evolve` command: train, tournament, play, games, experiment,
//! accuracy, replay, plot.
//!
//! [`run_cli_with`] is the whole command as a function: the standalone binary
//! runs it with [`StandaloneHooks`], the pip-installed console script (through
//! the binding crate) with hooks that draw the plots and run the Ray executor
//! in Python. Every subcommand and flag is declared once, in [`args`].

pub mod args;
mod failure;
mod games;
mod hooks;
mod interrupt;
mod play;
mod print;
mod replay;
mod study;
mod tournament;
mod train;

use std::ffi::OsString;

use clap::Parser;

use args::{Cli, Command};
use failure::Failure;
pub use hooks::{CliHooks, ExecutorChoice, StandaloneHooks, PLOTS_MODULE};
use print::errln;

/// Runs the command line `args` (program name first) as the standalone
/// binary does. Returns the exit code; never exits the process or panics on
/// bad input.
pub fn run_cli<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    run_cli_with(args, &StandaloneHooks)
}

/// [`run_cli`] with the plots and the executor of `train` provided by `hooks`.
pub fn run_cli_with<I, T>(args: I, hooks: &dyn CliHooks) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    // The command as it was invoked (`.venv/bin/sos-evolve` when it is not on PATH):
    // the hints it prints name that, so they work as written.
    let program = args
        .first()
        .map(|p| p.to_string_lossy().into_owned())
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "sos-evolve".into());
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        dispatch(cli, hooks, &program)
    })) {
        Ok(Ok(code)) => code,
        Ok(Err(Failure::Usage(e))) => {
            let _ = e.print();
            e.exit_code()
        }
        Ok(Err(Failure::Message(message))) => {
            errln!("error: {message}");
            1
        }
        Err(_) => {
            errln!("error: internal error in sos-evolve (a bug: please report it)");
            101
        }
    }
}

fn dispatch(cli: Cli, hooks: &dyn CliHooks, program: &str) -> Result<i32, Failure> {
    Ok(match cli.command {
        Command::Train(a) => train::train(*a, hooks, program)?,
        Command::Tournament(a) => tournament::tournament(&a)?,
        Command::Play(a) => play::play(a)?,
        Command::Games(a) => games::games(&a),
        Command::Experiment(a) => study::experiment(a)?,
        Command::Accuracy(a) => study::accuracy(a)?,
        Command::Replay(a) => replay::replay(&a)?,
        Command::Plot(a) => hooks.plot(&a.run_dir, a.out.as_deref())?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(args: &[&str]) -> i32 {
        run_cli(std::iter::once("sos-evolve").chain(args.iter().copied()))
    }

    #[test]
    fn bad_input_gives_a_nonzero_code_not_a_panic() {
        assert_eq!(
            run(&["games", "--population", "1", "--generations", "5"]),
            2
        );
        assert_eq!(run(&["train", "--ranking", "knockout"]), 2);
        assert_eq!(run(&["train", "--hidden", "65"]), 2);
        assert_eq!(run(&["train", "--generations", "-5"]), 2);
        assert_eq!(run(&["train", "--address", "h:1"]), 2);
        assert_eq!(run(&["frobnicate"]), 2);
        assert_eq!(
            run(&["play", "/nonexistent/a.json", "/nonexistent/b.json"]),
            1
        );
        assert_eq!(run(&["tournament", "/nonexistent/run"]), 1);
        assert_eq!(run(&["train", "--config", "/nonexistent/c.toml"]), 1);
        assert_eq!(run(&["train", "--resume", "/nonexistent/run"]), 1);
        assert_eq!(run(&["--help"]), 0);
    }

    #[test]
    fn train_tournament_and_play_end_to_end() {
        let dir = std::env::temp_dir().join(format!("sos-cli-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let cfg = dir.with_extension("toml");
        std::fs::write(
            &cfg,
            "population = 6\ngenerations = 4\nhidden = 1\nhall_of_fame_interval = 1\n[match]\nmax_cycles = 40\nplayers_per_team = 3\n",
        )
        .unwrap();
        let d = dir.to_str().unwrap();
        let c = cfg.to_str().unwrap();
        assert_eq!(
            run(&[
                "train",
                "--config",
                c,
                "--out",
                d,
                "--quiet",
                "--threads",
                "2"
            ]),
            0
        );
        // A second start in the same directory is refused.
        assert_eq!(run(&["train", "--config", c, "--out", d, "--quiet"]), 1);
        assert_eq!(
            run(&["train", "--resume", d, "--generations", "5", "--quiet"]),
            0
        );
        assert_eq!(run(&["train", "--resume", d, "--seed", "9", "--quiet"]), 1);
        assert_eq!(run(&["tournament", d]), 0);
        assert_eq!(run(&["tournament", d, "--json"]), 0);
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("tournament.json")).unwrap())
                .unwrap();
        assert_eq!(t["champions"], 5);
        assert_eq!(t["games"], 20);
        let champ = dir.join("champion.json");
        let first = dir.join("hall_of_fame").join("gen-000000.json");
        // `play` uses the paper's default game; the genomes play any team size.
        assert_eq!(
            run(&[
                "play",
                champ.to_str().unwrap(),
                first.to_str().unwrap(),
                "--seed",
                "3"
            ]),
            0
        );
        // A damaged genome file is a clear error.
        std::fs::write(
            dir.join("bad.json"),
            "{\"format\": \"sos-evolve-genome\", \"version\": 1",
        )
        .unwrap();
        assert_eq!(
            run(&[
                "play",
                dir.join("bad.json").to_str().unwrap(),
                first.to_str().unwrap()
            ]),
            1
        );
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_file(&cfg).unwrap();
    }

    #[test]
    fn train_on_a_scenario_keeps_its_game_and_refuses_unknown_names() {
        let dir = std::env::temp_dir().join(format!("sos-cli-scenario-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let d = dir.to_str().unwrap();
        let args = [
            "train",
            "--scenario",
            "3v1-keeper",
            "--population",
            "4",
            "--generations",
            "2",
            "--hidden",
            "1",
            "--benchmark-interval",
            "1",
            "--out",
            d,
            "--quiet",
            "--threads",
            "1",
        ];
        assert_eq!(run(&args), 0);
        let game = crate::train::run_match_config(&dir).unwrap();
        assert_eq!(
            game,
            sos_soccer::scenario::scenario("3v1-keeper").unwrap().config
        );
        let unknown = dir.with_extension("unknown");
        let u = unknown.to_str().unwrap();
        assert_eq!(
            run(&["train", "--scenario", "3v1", "--out", u, "--quiet"]),
            1
        );
        assert!(!unknown.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
