//! `sos-evolve experiment CONFIG.toml` and `sos-evolve accuracy RUN_DIR`.

use serde::Serialize;

use super::args::{AccuracyArgs, ExperimentArgs};
use crate::evaluate::LocalExecutor;
use crate::study::accuracy::{
    self, summarize_accuracy, GroupSummary, PopulationAccuracy, Stat, Summary,
};
use crate::study::{
    self, ExperimentConfig, ExperimentOptions, ACCURACY_FILE, OUTCOME_FILE, SUMMARY_FILE,
};

fn out_line(s: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stdout(), "{s}");
}

fn fmt_stat(s: &Stat) -> String {
    format!("{:.3} ± {:.3}", s.mean, s.sd)
}

/// The rankings at their full cost only (the per-round rows are in the JSON).
fn full_cost(summaries: &[Summary], n: usize) -> Vec<Summary> {
    summaries
        .iter()
        .filter(|s| accuracy::is_full_cost(s.rounds, n))
        .cloned()
        .collect()
}

fn method_label(s: &Summary) -> String {
    match s.rounds {
        Some(r) => format!("{} ({r} rd)", s.method),
        None => s.method.clone(),
    }
}

fn print_summaries(summaries: &[Summary]) {
    out_line(&format!(
        "{:<22} {:>6}  {:>15}  {:>15}  {:>15}  {:>15}  {:>10}",
        "method",
        "games",
        "tau-b (keys)",
        "tau (orders)",
        "champion agrees",
        "elite overlap",
        "champ. place"
    ));
    for s in summaries {
        out_line(&format!(
            "{:<22} {:>6}  {:>15}  {:>15}  {:>15}  {:>15}  {:>10.2}",
            method_label(s),
            s.games_per_ranking,
            fmt_stat(&s.tau_b),
            fmt_stat(&s.tau_order),
            fmt_stat(&s.champion_agreement),
            fmt_stat(&s.elite_overlap),
            s.champion_reference_place.mean
        ));
    }
}

/// The `experiment` subcommand.
pub(super) fn experiment(a: ExperimentArgs) -> Result<i32, String> {
    let mut config = ExperimentConfig::from_toml_file(&a.config).map_err(|e| e.to_string())?;
    if let Some(o) = a.out {
        config.out_dir = o;
    }
    if let Some(t) = a.threads {
        config.threads = t as usize;
    }
    let summary = study::run(
        &config,
        ExperimentOptions {
            force: a.force,
            redo_analysis: a.redo_analysis,
            verbose: !a.quiet,
        },
    )
    .map_err(|e| e.to_string())?;
    if a.json {
        out_line(&serde_json::to_string_pretty(&summary).expect("a summary serializes"));
        return Ok(0);
    }
    out_line(&format!(
        "experiment in {}: population {}, elite {}",
        config.out_dir.display(),
        summary.population,
        summary.elite
    ));
    for r in &summary.runs {
        out_line(&format!(
            "  {:<15} seed {:<4} {:>5} generations {:>8} games {:>8.1} s",
            r.ranking, r.seed, r.generations, r.games_total, r.wall_s
        ));
    }
    if let Some(acc) = &summary.accuracy {
        out_line(&format!(
            "ranking accuracy against the pooled round robins of the same population ({} pooled; mean ± sd over populations and trials):",
            config.accuracy.reference_round_robins
        ));
        print_summaries(&full_cost(acc, summary.population));
    }
    for (label, rows) in [
        (
            format!("equal games ({} per run)", summary.at_games.unwrap_or(0)),
            &summary.equal_games,
        ),
        (
            format!(
                "equal generations (generation {})",
                summary.at_generation.unwrap_or(0)
            ),
            &summary.equal_generations,
        ),
    ] {
        out_line(&format!(
            "cross-tournament at {label}: score against the other arms' champions"
        ));
        for h in rows {
            out_line(&format!(
                "  {:<15} {:>5} games  {}W {}D {}L  score {:.3}",
                h.arm, h.games, h.wins, h.draws, h.losses, h.score
            ));
        }
    }
    out_line(&format!(
        "results: {}/{{{ACCURACY_FILE},{OUTCOME_FILE},{SUMMARY_FILE}}}",
        config.out_dir.display()
    ));
    Ok(0)
}

/// The `accuracy` subcommand.
pub(super) fn accuracy(a: AccuracyArgs) -> Result<i32, String> {
    let files = accuracy::run_populations(&a.run_dir).map_err(|e| e.to_string())?;
    let first = accuracy::load_population(&files[0]).map_err(|e| e.to_string())?;
    let executor = LocalExecutor::new(first.config.game.clone(), a.threads as usize)
        .map_err(|e| e.to_string())?;
    let pops = accuracy::measure_files(
        &executor,
        &files,
        a.generations.as_deref(),
        a.trials,
        a.reference_round_robins,
    )
    .map_err(|e| e.to_string())?;
    if pops.is_empty() {
        return Err(format!(
            "{}: no saved population of the generations asked for",
            a.run_dir.display()
        ));
    }
    let n = first.population.len();
    let (overall, by_generation, _) = summarize_accuracy(&pops);
    if a.json {
        #[derive(Serialize)]
        struct Out<'a> {
            run_dir: String,
            population: usize,
            populations: &'a [PopulationAccuracy],
            overall: &'a [Summary],
            by_generation: &'a [GroupSummary],
        }
        let out = Out {
            run_dir: a.run_dir.display().to_string(),
            population: n,
            populations: &pops,
            overall: &overall,
            by_generation: &by_generation,
        };
        out_line(&serde_json::to_string_pretty(&out).expect("results serialize"));
        return Ok(0);
    }
    out_line(&format!(
        "ranking accuracy of {} (population {n}, {} trials per population) against {} pooled round robin(s):",
        a.run_dir.display(),
        a.trials,
        a.reference_round_robins
    ));
    for g in &by_generation {
        out_line(&format!("{}:", g.group));
        print_summaries(&full_cost(&g.summaries, n));
    }
    out_line("all populations, every round count:");
    print_summaries(&overall);
    Ok(0)
}
