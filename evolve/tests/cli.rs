//! The `sos-evolve` binary as a user meets it: what it prints, its help, and
//! its errors for bad numbers and for what only the Python package can do.

use std::path::PathBuf;
use std::process::{Command, Output};

fn sos_evolve(args: &[&str]) -> Output {
    sos_evolve_with(args, &[])
}

fn sos_evolve_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_sos-evolve"));
    command.args(args);
    for (k, v) in env {
        command.env(k, v);
    }
    command.output().expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sos-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The paper's Table 2, worked by hand:
/// - population 20: ceil(log2 20) = 5 rounds (16 < 20 <= 32) of 10 games = 50
///   a generation, x 5000 = 250 000; a round robin 20 x 19 / 2 = 190 a
///   generation, x 5000 = 950 000; saving 1 - 250 000 / 950 000 = 14/19 =
///   73.68%: "74%", the paper's figure.
/// - population 50: ceil(log2 50) = 6 rounds (32 < 50 <= 64) of 25 games =
///   150, x 2000 = 300 000; a round robin 50 x 49 / 2 = 1225, x 2000 =
///   2 450 000; saving 1 - 300 000 / 2 450 000 = 43/49 = 87.76%: rounded 88%,
///   where the paper prints 87% (truncated).
#[test]
fn games_prints_table_2() {
    let o = sos_evolve(&["games", "--population", "20", "--generations", "5000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        "population 20, 5 000 generations\n\
         Swiss system: 5 rounds x 10 games = 50 games a generation, 250 000 games in all\n\
         round robin:  190 games a generation, 950 000 games in all\n\
         saving: 74% fewer games (73.68% = 1 - 250 000 / 950 000)\n\
         paper, Table 2: 250 000 games, acceleration rate 74% (the same figure, rounded)\n"
    );
    let o = sos_evolve(&["games", "--population", "50", "--generations", "2000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        "population 50, 2 000 generations\n\
         Swiss system: 6 rounds x 25 games = 150 games a generation, 300 000 games in all\n\
         round robin:  1225 games a generation, 2 450 000 games in all\n\
         saving: 88% fewer games (87.76% = 1 - 300 000 / 2 450 000)\n\
         paper, Table 2: 300 000 games, acceleration rate 87% (the paper truncates where these figures round)\n"
    );
    let o = sos_evolve(&[
        "games",
        "--population",
        "50",
        "--generations",
        "2000",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["swiss_rounds"], 6);
    assert_eq!(v["swiss_per_generation"], 150);
    assert_eq!(v["round_robin_per_generation"], 1225);
    assert_eq!(v["swiss_total"], 300_000);
    assert_eq!(v["round_robin_total"], 2_450_000);
    assert!((v["saving"].as_f64().unwrap() - 43.0 / 49.0).abs() < 1e-12);
    assert_eq!(v["saving_percent"], 87.8);
    assert_eq!(v["paper_table_2"]["games"], 300_000);
    assert_eq!(v["paper_table_2"]["acceleration_percent"], 87);
    // A population outside the paper's table prints no paper line.
    let o = sos_evolve(&["games", "--population", "8", "--generations", "3"]);
    assert!(o.status.success());
    assert!(
        stdout(&o).contains("3 rounds x 4 games = 12 games a generation, 36 games in all"),
        "{}",
        stdout(&o)
    );
    assert!(!stdout(&o).contains("paper"));
}

/// Every subcommand has a help page, and each lists the options users are
/// told about (README, the issue): the plot and Ray options included.
#[test]
fn help_is_complete_for_every_subcommand() {
    let o = sos_evolve(&["--help"]);
    assert!(o.status.success());
    for sub in [
        "train",
        "tournament",
        "play",
        "games",
        "experiment",
        "accuracy",
        "replay",
        "plot",
    ] {
        assert!(stdout(&o).contains(sub), "--help lacks {sub}");
    }
    let expect: [(&str, &[&str]); 8] = [
        (
            "train",
            &[
                "--config",
                "--population",
                "--generations",
                "--hidden",
                "--ranking",
                "--strategy",
                "cmaes",
                "openai-es",
                "--seed",
                "--threads",
                "--out",
                "--hall-of-fame-interval",
                "--checkpoint-interval",
                "--resume",
                "--time-budget",
                "--force",
                "--quiet",
                "--plot",
                "--executor",
                "--restart-after",
                "--restart-margin",
                "--restart-early-margin",
                "--ladder",
                "--ladder-margin",
                "--keep-best",
                "--playoff-games",
                "--curriculum",
                "--curriculum-success",
                "--curriculum-games",
                "--curriculum-patience",
                "restarts",
                "strong",
                "--address",
                "--games-per-task",
                "local",
                "ray",
                "swiss",
                "round-robin",
                "random-pairing",
                "trueskill",
            ],
        ),
        ("tournament", &["RUN_DIR", "--json", "--seed", "--threads"]),
        (
            "play",
            &[
                "<A>",
                "<B>",
                "--seed",
                "--match-config",
                "--json",
                "--replay",
            ],
        ),
        ("games", &["--population", "--generations", "--json"]),
        (
            "experiment",
            &[
                "CONFIG",
                "--out",
                "--threads",
                "--force",
                "--redo-analysis",
                "--quiet",
                "--json",
            ],
        ),
        (
            "accuracy",
            &[
                "RUN_DIR",
                "--generations",
                "--trials",
                "--threads",
                "--json",
            ],
        ),
        ("replay", &["FILE", "--html"]),
        (
            "plot",
            &["RUN_DIR", "--out", "'.[plots]' in the sos-soccer checkout"],
        ),
    ];
    for (sub, flags) in expect {
        let o = sos_evolve(&[sub, "--help"]);
        assert!(o.status.success(), "{sub} --help: {}", stderr(&o));
        let help = stdout(&o);
        for flag in flags {
            assert!(help.contains(flag), "`{sub} --help` lacks {flag}:\n{help}");
        }
        // Doc comments are the help text: no rustdoc links may leak into it.
        assert!(
            !help.contains("[`"),
            "`{sub} --help` shows a rustdoc link:\n{help}"
        );
    }
    // The hidden test option stays hidden.
    assert!(!stdout(&sos_evolve(&["train", "--help"])).contains("--stop-after"));
}

#[test]
fn the_summary_counts_the_restarts() {
    // Small, unjudgeable teams in 10 generations: no island reaches a goal a
    // game against chase, so every judging 4 or more generations into a start
    // restarts it (generations 3, 7; the start at 8 is 2 old at generation 9)
    // when the early check never fires (a margin below every score). With
    // one above every score, each judging from 2 generations in restarts
    // (1, 3, 5, 7; the one at 9, the last, bred a start that never ran).
    let out = tmp("restarts-summary");
    let d = out.to_str().unwrap();
    for (early, restarts) in [("-1e5", "; 2 restarts)"), ("1e5", "; 4 restarts)")] {
        let o = sos_evolve(&[
            "train",
            "--preset",
            "restarts",
            "--population",
            "16",
            "--generations",
            "10",
            "--recolonize-interval",
            "2",
            "--restart-after",
            "4",
            "--restart-early-margin",
            early,
            "--benchmark-interval",
            "0",
            "--out",
            d,
            "--force",
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stdout(&o).contains("trained 10 generations (") && stdout(&o).contains(restarts),
            "{early}: {}",
            stdout(&o)
        );
    }
    let o = sos_evolve(&["train", "--restart-after", "5", "--out", d, "--force"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("ga.restart_after"), "{}", stderr(&o));
    // A ladder rung any team climbs (the margin is below every score).
    let ladder_run = |preset: &str, playoff: &str| {
        sos_evolve(&[
            "train",
            "--preset",
            preset,
            "--playoff-games",
            playoff,
            "--population",
            "16",
            "--generations",
            "4",
            "--recolonize-interval",
            "2",
            "--restart-after",
            "0",
            "--opponents",
            "still",
            "--ladder",
            "random",
            "--ladder-margin",
            "-1e5",
            "--benchmark-interval",
            "0",
            "--out",
            d,
            "--force",
            "--quiet",
        ])
    };
    let o = ladder_run("restarts", "0");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("; ladder climbed to random)"),
        "{}",
        stdout(&o)
    );
    // The same run keeping the best champion: the summary names its
    // generation, a judged one (every 2nd: 1 or 3), and champion.json is it.
    let o = ladder_run("strong", "0");
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let kept = ["1", "3"]
        .into_iter()
        .find(|g| {
            text.contains(&format!(
                "champion.json (kept from generation {g} by its judgings)"
            ))
        })
        .unwrap_or_else(|| panic!("{text}"));
    let champion: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("champion.json")).unwrap()).unwrap();
    assert_eq!(champion["provenance"]["generation"].to_string(), kept);
    // With the preset's playoff: the summary names its pick and its record,
    // which holds the pick's games against both opponents.
    let o = ladder_run("strong", "80");
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let playoff = out.join("playoff.json");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&playoff).unwrap()).unwrap();
    let n = record["candidates"].as_array().unwrap().len();
    let named = if n == 1 {
        "1 candidate"
    } else {
        &format!("{n} candidates")
    };
    assert!(
        text.contains(&format!(
            "chosen by the playoff of {named}: {}",
            playoff.display()
        )),
        "{text}"
    );
    let chosen = &record["candidates"][record["chosen"].as_u64().unwrap() as usize];
    assert_eq!(chosen["against"].as_array().unwrap().len(), 2, "{record}");
    assert_eq!(chosen["against"][1]["opponent"], "random");
    assert_eq!(chosen["against"][1]["games"], 80);
    // A resume may change it (no generation depends on it); odd counts are refused.
    let o = sos_evolve(&["train", "--resume", d, "--playoff-games", "0", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!playoff.exists());
    for (flag, says) in [
        (vec!["--keep-best"], "ga.keep_best"),
        (vec!["--keep-best", "maybe"], "--keep-best"),
        (vec!["--playoff-games", "3"], "playoff_games"),
        (vec!["--playoff-games", "-2"], "an integer in 0..=1000"),
        (vec!["--playoff-games", "x"], "an integer in 0..=1000"),
    ] {
        let mut args = vec!["train", "--out", d, "--force"];
        args.extend(flag);
        let o = sos_evolve(&args);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
    let o = sos_evolve(&["train", "--ladder", "chase", "--out", d, "--force"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("opponents.ladder"), "{}", stderr(&o));
    let o = sos_evolve(&["train", "--ladder", "keeper", "--out", d, "--force"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--ladder keeper"), "{}", stderr(&o));
    let o = sos_evolve(&[
        "train",
        "--restart-early-margin",
        "nan",
        "--out",
        d,
        "--force",
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("restart_early_margin"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_numbers_say_what_is_allowed() {
    let out = tmp("bad-numbers");
    let d = out.to_str().unwrap();
    for (args, message) in [
        (
            vec!["train", "--generations", "-5", "--out", d],
            "invalid value '-5' for '--generations <GENERATIONS>': expected an integer >= 1",
        ),
        (
            vec!["train", "--generations", "0", "--out", d],
            "invalid value '0' for '--generations <GENERATIONS>': expected an integer >= 1",
        ),
        (
            vec!["train", "--generations", "2.5", "--out", d],
            "expected an integer >= 1",
        ),
        (
            vec!["train", "--population", "1", "--out", d],
            "expected an integer in 2..=100000",
        ),
        (
            vec!["train", "--hidden", "-1", "--out", d],
            "expected an integer in 0..=64",
        ),
        (
            vec!["train", "--threads", "2000", "--out", d],
            "expected 0 (one per core) or an integer in 1..=1024",
        ),
        (
            vec!["train", "--seed", "-3", "--out", d],
            "expected an integer in 0..=18446744073709551615",
        ),
        (
            vec!["train", "--games-per-task", "0", "--executor", "ray"],
            "expected an integer >= 1",
        ),
        (
            vec!["games", "--population", "20", "--generations", "-1"],
            "expected an integer >= 1",
        ),
        (
            vec!["accuracy", "x", "--trials", "0"],
            "expected an integer >= 1",
        ),
        (
            vec!["train", "--time-budget", "0", "--out", d],
            "expected a number of seconds > 0",
        ),
        (
            vec!["train", "--time-budget", "-5", "--out", d],
            "expected a number of seconds > 0",
        ),
        (
            vec!["train", "--time-budget", "inf", "--out", d],
            "expected a number of seconds > 0",
        ),
        (
            vec!["accuracy", "x", "--reference-round-robins", "0"],
            "expected an integer >= 1",
        ),
        (
            vec!["train", "--executor", "spark"],
            "possible values: local, ray",
        ),
        (
            vec!["train", "--address", "h:1", "--out", d],
            "--address only applies to a Ray cluster: add --executor ray",
        ),
        (
            vec!["train", "--address", "h:1", "--games-per-task", "4"],
            "--address and --games-per-task only apply to a Ray cluster",
        ),
    ] {
        let o = sos_evolve(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panic"), "{args:?}");
    }
    // A rejected command line starts nothing.
    assert!(!out.exists());
}

/// What lives in the Python package is a clear error in the binary when it is
/// missing, before anything is trained or written.
#[test]
fn ray_and_plots_need_the_python_package() {
    let out = tmp("python-only");
    let d = out.to_str().unwrap();
    let o = sos_evolve(&["train", "--executor", "ray", "--out", d, "--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--executor ray needs the pip-installed sos-evolve"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    // No such Python, and a Python without the package (`false` fails every import).
    for (python, why) in [
        ("/nonexistent/python3", "cannot run /nonexistent/python3"),
        ("false", "false cannot import sos_soccer_env.media.plots"),
    ] {
        let env = [("SOS_EVOLVE_PYTHON", python)];
        let o = sos_evolve_with(&["plot", d], &env);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(why), "{err}");
        assert!(
            err.contains("pip install '.[plots]' in the sos-soccer checkout"),
            "{err}"
        );
        let o = sos_evolve_with(&["train", "--plot", "--out", d, "--quiet"], &env);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains(why));
        assert!(!out.exists(), "train --plot trained without a way to plot");
    }
}

/// Issue 15: two trainers on one `--out` (the second gets a clear error while
/// the first runs, and the run ends as one run), and an `--out` holding a
/// user's own files that is not a run.
#[test]
fn two_trainers_on_one_out_and_a_folder_that_is_not_a_run() {
    let out = tmp("busy");
    let dir = out.to_str().unwrap();
    let flags = [
        "--population",
        "6",
        "--hidden",
        "1",
        "--checkpoint-interval",
        "1",
        "-q",
    ];
    let mut first = Command::new(env!("CARGO_BIN_EXE_sos-evolve"));
    first
        .args(["train", "--generations", "100000", "--out", dir])
        .args(flags)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    let mut first = first.spawn().unwrap();
    // Wait for its first checkpoint, so the second sees a run.
    let start = std::time::Instant::now();
    while !out.join("checkpoint.json").exists() {
        assert!(
            start.elapsed().as_secs() < 60,
            "the first trainer never wrote"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // The message names the directory and the lock file the other trainer holds.
    let busy = format!(
        "another sos-evolve is using {dir} (it holds the lock on {})",
        out.join(".sos-evolve.lock").display()
    );
    for args in [
        vec!["train", "--resume", dir],
        vec!["train", "--out", dir, "--force"],
        vec!["train", "--out", dir],
    ] {
        let o = sos_evolve(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(&busy), "{args:?}: {}", stderr(&o));
    }
    first.kill().unwrap();
    first.wait().unwrap();
    // The lock went with the killed process: the run resumes, as one run.
    let text = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    let checkpoint: serde_json::Value = serde_json::from_str(&text).unwrap();
    let done = checkpoint["next_generation"].as_u64().unwrap();
    let more = (done + 2).to_string();
    let o = sos_evolve(&["train", "--resume", dir, "--generations", &more, "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let log = std::fs::read_to_string(out.join("log.jsonl")).unwrap();
    assert_eq!(log.lines().count() as u64, done + 2);
    std::fs::remove_dir_all(&out).unwrap();

    // A folder with the user's champion.json and config.toml, no log or checkpoint.
    let mine = tmp("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("champion.json"), "my champion").unwrap();
    std::fs::write(mine.join("config.toml"), "# my notes").unwrap();
    let m = mine.to_str().unwrap();
    let o = sos_evolve(&[
        "train",
        "--generations",
        "2",
        "--out",
        m,
        "--population",
        "4",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds files but no run (champion.json, config.toml)"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("champion.json")).unwrap(),
        "my champion"
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("config.toml")).unwrap(),
        "# my notes"
    );
    std::fs::remove_dir_all(&mine).unwrap();
}

/// The hints at the end of a run name the command as it was invoked (here the
/// binary's full path, not a bare `sos-evolve` that PATH may not find).
#[test]
fn hints_name_the_command_as_invoked() {
    let out = tmp("invoked-as");
    let d = out.to_str().unwrap();
    let o = sos_evolve(&[
        "train",
        "--population",
        "4",
        "--generations",
        "3",
        "--stop-after",
        "1",
        "--hidden",
        "0",
        "--out",
        d,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bin = env!("CARGO_BIN_EXE_sos-evolve");
    let text = stdout(&o);
    assert!(
        text.contains(&format!("continue with: {bin} train --resume {d}")),
        "{text}"
    );
    assert!(
        text.contains(&format!("rank them with: {bin} tournament {d}")),
        "{text}"
    );
    // One generation done: the hall of fame holds generation 0's champion alone.
    assert_eq!(
        std::fs::read_dir(out.join("hall_of_fame")).unwrap().count(),
        1
    );
    assert!(text.contains("(1 champion; rank them"), "{text}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// `--curriculum`: the summary says how far it got, the log has each stage,
/// and bad names, shares and counts say what is allowed and start nothing.
#[test]
fn a_curriculum_is_reported_and_its_bad_settings_are_refused() {
    let out = tmp("curriculum");
    let d = out.to_str().unwrap();
    let o = sos_evolve(&[
        "train",
        "--preset",
        "chase",
        "--curriculum",
        "penalty-empty-goal,empty-goal",
        "--curriculum-success",
        "0.5",
        "--curriculum-games",
        "4",
        "--population",
        "4",
        "--seed",
        "1",
        "--generations",
        "4",
        "--benchmark-interval",
        "0",
        "--out",
        d,
        "--threads",
        "1",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let log = std::fs::read_to_string(out.join("log.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let passed = lines.iter().filter(|l| l.get("advanced").is_some()).count();
    assert_eq!(lines[0]["stage"], "penalty-empty-goal");
    // This seed's champion passes the penalty at generation 2 (2 of 4 checks, the
    // bar exactly), and not yet the empty goal.
    assert_eq!(passed, 1, "{log}");
    assert_eq!(
        (
            lines[2]["stage_success"].as_f64(),
            lines[3]["stage"].as_str()
        ),
        (Some(0.5), Some("empty-goal"))
    );
    assert!(
        stdout(&o).contains(&format!("curriculum: {passed} of 2 scenarios done")),
        "{}",
        stdout(&o)
    );
    let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(
        config.contains("[curriculum]") && config.contains("success = 0.5"),
        "{config}"
    );
    // The curriculum is fixed for the run; the refusal names it, not an
    // option left at its default (the run's population is 4, the default 20).
    let o = sos_evolve(&["train", "--resume", d, "--curriculum", "empty-goal"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`curriculum` cannot change when resuming"),
        "{}",
        stderr(&o)
    );
    // The same curriculum again is no change: the run goes on.
    let o = sos_evolve(&[
        "train",
        "--resume",
        d,
        "--curriculum",
        "penalty-empty-goal,empty-goal",
        "--generations",
        "4",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("trained 4 generations"),
        "{}",
        stdout(&o)
    );
    // A run without one writes no [curriculum] table.
    let plain = tmp("no-curriculum");
    let p = plain.to_str().unwrap();
    let o = sos_evolve(&[
        "train",
        "--generations",
        "1",
        "--population",
        "4",
        "--out",
        p,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!std::fs::read_to_string(plain.join("config.toml"))
        .unwrap()
        .contains("[curriculum]"));
    let bad = tmp("bad-curriculum");
    let b = bad.to_str().unwrap();
    for (flag, says) in [
        (
            vec!["--curriculum", "3v1"],
            "--curriculum: unknown scenario \"3v1\"; the scenarios are penalty-empty-goal",
        ),
        (
            vec!["--curriculum", "empty-goal", "--curriculum-success", "0"],
            "`curriculum.success` = 0: expected a share in (0, 1]",
        ),
        (
            vec!["--curriculum", "empty-goal", "--curriculum-success", "1.5"],
            "expected a share in (0, 1]",
        ),
        (
            vec!["--curriculum-games", "0"],
            "expected an integer in 1..=1000",
        ),
    ] {
        let mut args = vec!["train", "--out", b];
        args.extend(flag);
        let o = sos_evolve(&args);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
        assert!(!stderr(&o).contains("panic"));
        assert!(!bad.exists());
    }
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&plain).unwrap();
}
