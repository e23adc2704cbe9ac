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
                // Three lines of at most 80 columns: the bar, the champion's
                // own games, the latest benchmark (see `Reporter::report`).
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{elapsed_precise} [{bar:30}] gen {pos}/{len} ETA {eta}\n{msg}",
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
        if let Reporter::Bar(bar) = self {
            bar.set_position(line.generation + 1);
            bar.set_message(bar_message(line, benchmark));
            return;
        }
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
            Reporter::Bar(_) => {}
        }
    }

    /// Ends the display: the bar is cleared and its last message stays as
    /// plain lines, so what follows starts on a line of its own.
    pub(crate) fn finish(&self) {
        if let Reporter::Bar(bar) = self {
            let last = bar.message();
            bar.finish_and_clear();
            if !last.is_empty() {
                err_line(format_args!("{last}"));
            }
        }
    }
}

/// The columns of a terminal line the bar's message lines keep to.
const COLUMNS: usize = 80;

/// The bar's two message lines, each at most [`COLUMNS`] wide: the champion's
/// record in its own games and what it did per game, then the latest benchmark
/// (as many opponents as fit, strongest first).
pub(crate) fn bar_message(line: &LogLine, benchmark: &str) -> String {
    let c = &line.champion;
    let n = c.games.max(1) as f64;
    let champion = format!(
        "champion {}-{}-{} kicks {:.1} to-goal {:.1} goals {:.2} div {:.3}",
        c.wins,
        c.draws,
        c.losses,
        c.counts.counted_kicks as f64 / n,
        c.counts.ball_towards_goal as f64 / n,
        c.counts.goals as f64 / n,
        line.diversity
    );
    let mut bench = String::from("bench");
    if benchmark.is_empty() {
        bench.push_str(" (not yet)");
    }
    for part in benchmark.split(" | ").filter(|p| !p.is_empty()) {
        let sep = if bench == "bench" { " " } else { " | " };
        if bench.chars().count() + sep.len() + part.chars().count() > COLUMNS {
            break;
        }
        bench.push_str(sep);
        bench.push_str(part);
    }
    format!("{}\n{bench}", fit(&champion))
}

/// `text` cut to [`COLUMNS`] characters.
fn fit(text: &str) -> String {
    text.chars().take(COLUMNS).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::log::ChampionStats;

    #[test]
    fn the_bar_message_is_two_lines_of_80_columns_with_the_strongest_bots_first() {
        let line = LogLine {
            generation: 99,
            games: 80,
            games_total: 8000,
            round_robin_games_total: 27000,
            saving: 0.7,
            wall_s: 10.0,
            generation_s: 0.1,
            champion: ChampionStats {
                games: 4,
                wins: 3,
                draws: 1,
                losses: 0,
                ..Default::default()
            },
            diversity: 2.5,
            opponent_games: 80,
            opponents: vec!["chase".into()],
            benchmark: None,
            islands: None,
            islands_weakest: None,
            restarted: false,
            climbed: false,
            kept_score: None,
            kept: false,
            stage: None,
            stage_success: None,
            advanced: false,
            out_of_patience: false,
        };
        let bench = "pos 10% 1-3-16 2:30 | pass 45% 5-6-9 7:12 | chase 55% 6-12-2 9:3 | \
                     rand 100% 20-0-0 40:0 | still 100% 20-0-0 41:0";
        let message = bar_message(&line, bench);
        let lines: Vec<&str> = message.lines().collect();
        assert_eq!(lines.len(), 2, "{message}");
        assert!(lines.iter().all(|l| l.chars().count() <= 80), "{message}");
        assert!(lines[0].starts_with("champion 3-1-0 "), "{message}");
        // The first three opponents fit (68 columns); a fourth would make 93.
        assert_eq!(
            lines[1],
            "bench pos 10% 1-3-16 2:30 | pass 45% 5-6-9 7:12 | chase 55% 6-12-2 9:3"
        );
        assert_eq!(
            bar_message(&line, "").lines().nth(1),
            Some("bench (not yet)")
        );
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
