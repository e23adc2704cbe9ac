//! The progress display of a run: a bar with ETA on a terminal, a line per
//! generation otherwise.

use std::io::IsTerminal;

use super::config::TrainConfig;
use super::log::LogLine;

/// How the run reports progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// A bar with ETA on a terminal, a plain line per generation otherwise.
    Auto,
    /// A plain line per generation on stderr.
    Lines,
    /// Nothing.
    Quiet,
}

/// A line on stderr; a closed stderr is not worth a panic.
pub(crate) fn err_line(args: std::fmt::Arguments) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{args}");
}

/// The progress display.
pub(crate) enum Reporter {
    Bar(indicatif::ProgressBar),
    Lines,
    Quiet,
}

impl Reporter {
    pub(crate) fn new(progress: Progress, config: &TrainConfig, start: u64) -> Self {
        let terminal = std::io::stderr().is_terminal();
        match progress {
            Progress::Quiet => Reporter::Quiet,
            Progress::Lines => Reporter::Lines,
            Progress::Auto if !terminal => Reporter::Lines,
            Progress::Auto => {
                let bar = indicatif::ProgressBar::new(config.generations);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{elapsed_precise} [{bar:30}] gen {pos}/{len} ETA {eta} {wide_msg}",
                    )
                    .expect("a valid template")
                    .progress_chars("=> "),
                );
                bar.set_position(start);
                bar.reset_eta();
                Reporter::Bar(bar)
            }
        }
    }

    pub(crate) fn report(&self, line: &LogLine, generations: u64, benchmark: &str) {
        let c = &line.champion;
        let n = c.games.max(1) as f64;
        let summary = format!(
            "champion {}W {}D {}L, per game: coverage {:.0} near-ball {:.1} kicks {:.1} ball-to-goal {:.1} goals {:.2}; diversity {:.3}",
            c.wins,
            c.draws,
            c.losses,
            c.counts.coverage as f64 / n,
            c.counts.near_ball as f64 / n,
            c.counts.counted_kicks as f64 / n,
            c.counts.ball_towards_goal as f64 / n,
            c.counts.goals as f64 / n,
            line.diversity
        );
        let summary = if benchmark.is_empty() {
            summary
        } else {
            format!("{summary}; benchmark {benchmark}")
        };
        match self {
            Reporter::Quiet => {}
            Reporter::Lines => err_line(format_args!(
                "generation {}/{generations}: {} games ({} so far, a round robin: {}), {:.2} s; {summary}",
                line.generation + 1,
                line.games,
                line.games_total,
                line.round_robin_games_total,
                line.generation_s
            )),
            Reporter::Bar(bar) => {
                bar.set_position(line.generation + 1);
                bar.set_message(format!("{} games; {summary}", line.games_total));
            }
        }
    }

    pub(crate) fn finish(&self) {
        if let Reporter::Bar(bar) = self {
            bar.finish();
        }
    }
}

/// Where a run's warnings go: stderr for a person, a list for a test that
/// checks them (and keeps the test output clean).
#[derive(Clone, Copy, Debug, Default)]
pub enum Warnings<'a> {
    #[default]
    Stderr,
    Collect(&'a std::sync::Mutex<Vec<String>>),
}

impl Warnings<'_> {
    pub fn warn(&self, message: String) {
        match self {
            Warnings::Stderr => err_line(format_args!("warning: {message}")),
            Warnings::Collect(list) => list
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .push(message),
        }
    }
}
