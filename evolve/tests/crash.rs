//! Crash tests of `sos-evolve train` as a child process (issue 8, item 3):
//! - SIGKILL at random moments, many times, resuming each time: the final
//!   champion, hall of fame, log, playoff and checkpoint population are bit-identical
//!   to an uninterrupted run's, and no checkpoint ever goes backwards;
//! - SIGINT (Ctrl-C) stops after the generation with a checkpoint, exit 130,
//!   and SIGTERM likewise, exit 143;
//! - a full disk (a tiny tmpfs when root, and RLIMIT_FSIZE via `ulimit -f`)
//!   and a read-only out dir are a clear error that loses no checkpoint.
//!
//! `SOS_CRASH_ROUNDS=N` repeats the SIGKILL campaign N times with fresh
//! random kill times (default 1 in CI); every test prints its counts.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const BIN: &str = env!("CARGO_BIN_EXE_sos-evolve");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sos-crash-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The flags of the run every test uses (population 20, a checkpoint every generation).
fn run_flags(generations: u64) -> Vec<String> {
    [
        "--population",
        "20",
        "--generations",
        &generations.to_string(),
        "--hidden",
        "3",
        "--seed",
        "8",
        "--threads",
        "2",
        "--checkpoint-interval",
        "1",
        "--hall-of-fame-interval",
        "4",
        // A playoff at the end (about 15 generations' time): kills land in it too.
        "--opponents",
        "still",
        "--playoff-games",
        "200",
        "-q",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// `train --out run` when the run has no checkpoint yet, else `train --resume run`.
fn command(run: &Path, generations: u64) -> Command {
    let mut c = Command::new(BIN);
    c.arg("train");
    if run.join("checkpoint.json").exists() || run.join("checkpoint.prev.json").exists() {
        c.arg("--resume").arg(run);
        c.args([
            "--generations",
            &generations.to_string(),
            "--threads",
            "2",
            "-q",
        ]);
    } else {
        c.args(run_flags(generations)).arg("--out").arg(run);
    }
    c
}

fn spawn(mut c: Command, log: &Path) -> Child {
    let err = fs::File::create(log).unwrap();
    c.stdout(Stdio::null()).stderr(err).spawn().unwrap()
}

fn stderr_of(log: &Path) -> String {
    fs::read_to_string(log).unwrap_or_default()
}

/// Runs to the end without interruption (the reference).
fn uninterrupted(run: &Path, generations: u64, log: &Path) {
    let status = spawn(command(run, generations), log).wait().unwrap();
    assert!(status.success(), "reference run failed: {}", stderr_of(log));
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

/// The generation a checkpoint continues from, or None without one.
fn checkpoint_generation(run: &Path) -> Option<u64> {
    let p = run.join("checkpoint.json");
    let p = if p.exists() {
        p
    } else {
        run.join("checkpoint.prev.json")
    };
    let text = fs::read_to_string(p).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).expect("a checkpoint is whole JSON");
    v["next_generation"].as_u64()
}

/// Log lines without their timings.
fn log_lines(run: &Path) -> Vec<String> {
    fs::read_to_string(run.join("log.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["wall_s"] = 0.into();
            v["generation_s"] = 0.into();
            v.to_string()
        })
        .collect()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Asserts that `run` holds the very same results as the reference `want`.
fn assert_same_run(run: &Path, want: &Path) {
    assert_eq!(
        fs::read(run.join("champion.json")).unwrap(),
        fs::read(want.join("champion.json")).unwrap(),
        "champion.json differs from the uninterrupted run's"
    );
    let (a, b) = (
        json(&run.join("checkpoint.json")),
        json(&want.join("checkpoint.json")),
    );
    for key in [
        "population",
        "champion",
        "next_generation",
        "games_total",
        "round_robin_games_total",
    ] {
        assert_eq!(a[key], b[key], "checkpoint `{key}` differs");
    }
    assert_eq!(log_lines(run), log_lines(want), "log.jsonl differs");
    assert_eq!(
        fs::read(run.join("playoff.json")).ok(),
        fs::read(want.join("playoff.json")).ok(),
        "playoff.json differs"
    );
    let hof = |d: &Path| files_in(&d.join("hall_of_fame"));
    assert_eq!(hof(run), hof(want));
    for f in hof(want) {
        assert_eq!(
            fs::read(run.join("hall_of_fame").join(&f)).unwrap(),
            fs::read(want.join("hall_of_fame").join(&f)).unwrap(),
            "hall_of_fame/{f} differs"
        );
    }
    for d in [run.to_path_buf(), run.join("hall_of_fame")] {
        let temps: Vec<String> = files_in(&d)
            .into_iter()
            .filter(|n| n.contains(".tmp"))
            .collect();
        assert!(temps.is_empty(), "temp files left behind: {temps:?}");
    }
}

#[test]
fn sigkill_at_random_moments_then_resume_equals_an_uninterrupted_run() {
    const GENERATIONS: u64 = 40;
    let root = tmp("kill");
    let want = root.join("reference");
    let t = Instant::now();
    uninterrupted(&want, GENERATIONS, &root.join("reference.err"));
    let reference_s = t.elapsed().as_secs_f64();
    // Kill times scale with this machine's (and its load's) generation time.
    let generation_ms = (reference_s * 1000.0 / GENERATIONS as f64).max(5.0);
    let rounds: u64 = std::env::var("SOS_CRASH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let mut kills = 0u64;
    let mut starts = 0u64;
    let mut kills_before_first_checkpoint = 0u64;
    let mut kills_in_playoff = 0u64;
    for round in 0..rounds {
        let run = root.join(format!("run-{round}"));
        let err = root.join(format!("run-{round}.err"));
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + round);
        let mut last = 0;
        // Grows while kills keep landing before the next checkpoint, so a slow
        // (loaded) machine still makes progress.
        let mut patience = 1.0f64;
        for attempt in 0.. {
            let mut child = spawn(command(&run, GENERATIONS), &err);
            starts += 1;
            // The first kill inside generation 0 (before any checkpoint), then
            // mostly well inside a generation (~50 ms here), sometimes at start-up.
            let span = generation_ms * patience;
            let delay = if attempt == 0 {
                rng.random_range(0.3..0.9) * span
            } else if rng.random_bool(0.1) {
                rng.random_range(0.0..5.0)
            } else {
                rng.random_range(0.0..1.8) * span
            };
            std::thread::sleep(Duration::from_secs_f64(delay / 1000.0));
            let status: ExitStatus = match child.try_wait().unwrap() {
                Some(s) => s,
                None => {
                    child.kill().unwrap();
                    let s = child.wait().unwrap();
                    if s.code().is_none() {
                        kills += 1;
                        if last == 0 {
                            kills_before_first_checkpoint += 1;
                        }
                        // Every generation done: the kill landed in the playoff.
                        if last == GENERATIONS {
                            kills_in_playoff += 1;
                        }
                    }
                    s
                }
            };
            if let Some(code) = status.code() {
                assert_eq!(code, 0, "sos-evolve failed: {}", stderr_of(&err));
            }
            let now = checkpoint_generation(&run).unwrap_or(0);
            assert!(now >= last, "the checkpoint went back from {last} to {now}");
            patience = if now > last { 1.0 } else { patience * 1.3 };
            last = now;
            if status.success() {
                break;
            }
            assert!(starts < 100_000, "no progress");
        }
        assert_same_run(&run, &want);
        fs::remove_dir_all(&run).unwrap();
    }
    eprintln!(
        "crash: {rounds} round(s) of {GENERATIONS} generations, {starts} starts, {kills} SIGKILLs \
         ({kills_before_first_checkpoint} during generation 0, {kills_in_playoff} in the playoff); \
         uninterrupted run {reference_s:.1} s"
    );
    assert!(kills >= 10 * rounds, "only {kills} kills landed");
    assert!(kills_in_playoff >= rounds, "no kill landed in the playoff");
    fs::remove_dir_all(&root).unwrap();
}

/// Sends `signal` (a `kill -s` name) to the child.
fn signal(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .args(["-s", signal, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -s {signal} failed");
}

/// Waits until the run's log has `lines` lines.
fn wait_for_log(run: &Path, lines: usize, child: &mut Child) {
    let t = Instant::now();
    while fs::read_to_string(run.join("log.jsonl")).map_or(0, |s| s.lines().count()) < lines {
        assert!(child.try_wait().unwrap().is_none(), "exited too early");
        assert!(t.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn sigint_stops_cleanly_with_a_checkpoint() {
    stops_cleanly_with_a_checkpoint("INT", 130, "interrupted");
}

/// SIGTERM (a service manager, `kill`, a batch scheduler) is Ctrl-C's twin,
/// with its own exit code 143 (128 + 15).
#[test]
fn sigterm_stops_cleanly_with_a_checkpoint() {
    stops_cleanly_with_a_checkpoint("TERM", 143, "terminated (SIGTERM)");
}

/// `signal_name` during a 12-generation run: exit `code`, `message` on stderr,
/// a checkpoint whose log has exactly its generations, and a resume that
/// reaches the uninterrupted run's champion.
fn stops_cleanly_with_a_checkpoint(signal_name: &str, code: i32, message: &str) {
    const GENERATIONS: u64 = 12;
    let root = tmp(&format!("sig{signal_name}"));
    let want = root.join("reference");
    uninterrupted(&want, GENERATIONS, &root.join("reference.err"));
    let run = root.join("run");
    let err = root.join("run.err");
    let mut child = spawn(command(&run, GENERATIONS), &err);
    wait_for_log(&run, 3, &mut child);
    signal(&child, signal_name);
    let status = child.wait().unwrap();
    let stderr = stderr_of(&err);
    assert_eq!(status.code(), Some(code), "{stderr}");
    assert!(stderr.contains(message), "{stderr}");
    let at = checkpoint_generation(&run).expect("a checkpoint on the signal");
    assert!((3..GENERATIONS).contains(&at), "stopped at {at}");
    // The log holds exactly the generations the checkpoint covers.
    assert_eq!(log_lines(&run).len() as u64, at);
    let status = spawn(command(&run, GENERATIONS), &err).wait().unwrap();
    assert!(status.success(), "{}", stderr_of(&err));
    assert_same_run(&run, &want);
    eprintln!(
        "SIG{signal_name}: stopped at generation {at} of {GENERATIONS}, exit {code}, resumed to the same champion"
    );
    fs::remove_dir_all(&root).unwrap();
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.trim_ascii() == b"0")
}

/// A tmpfs of `size` mounted at `dir`, unmounted on drop. None (with the
/// reason printed) when not root or mounting is not allowed here.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        if !is_root() {
            eprintln!("SKIP tmpfs part: not root (mount needs CAP_SYS_ADMIN)");
            return None;
        }
        fs::create_dir_all(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!("SKIP tmpfs part: `mount -t tmpfs` is not allowed here");
            return None;
        }
        Some(Tmpfs(dir.to_path_buf()))
    }

    fn remount(&self, options: &str) {
        let ok = Command::new("mount")
            .args(["-o", &format!("remount,{options}")])
            .arg(&self.0)
            .status()
            .unwrap()
            .success();
        assert!(ok, "remount {options} failed");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Fills the file system of `dir` until at most `leave` bytes are free.
fn fill(dir: &Path, leave: u64) {
    use std::io::Write;
    let mut f = fs::File::create(dir.join("filler")).unwrap();
    let chunk = vec![0xa5u8; 4096];
    let mut written = 0u64;
    loop {
        let free = free_bytes(dir);
        if free <= leave {
            break;
        }
        let n = (free - leave).min(chunk.len() as u64) as usize;
        if f.write_all(&chunk[..n]).is_err() || f.flush().is_err() {
            break;
        }
        written += n as u64;
        assert!(written < 1 << 30);
    }
}

fn free_bytes(dir: &Path) -> u64 {
    let out = Command::new("df")
        .args(["-B1", "--output=avail"])
        .arg(dir)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .nth(1)
        .and_then(|l| l.trim().parse().ok())
        .unwrap()
}

/// Runs `command` to its end; returns (status, stderr).
fn run_to_end(c: Command, err: &Path) -> (ExitStatus, String) {
    let status = spawn(c, err).wait().unwrap();
    (status, stderr_of(err))
}

/// The checkpoint files of a run and their bytes.
fn checkpoints(run: &Path) -> Vec<(String, Vec<u8>)> {
    ["checkpoint.json", "checkpoint.prev.json"]
        .iter()
        .filter_map(|n| fs::read(run.join(n)).ok().map(|b| (n.to_string(), b)))
        .collect()
}

#[test]
fn full_disk_is_a_clear_error_and_loses_no_checkpoint() {
    const FIRST: u64 = 4;
    const ALL: u64 = 10;
    let root = tmp("full");
    let want = root.join("reference");
    uninterrupted(&want, ALL, &root.join("reference.err"));
    let err = root.join("err");
    let mut tried = 0;
    // The file each failed run could not write.
    let mut failed_on: Vec<String> = Vec::new();
    let file_of = |e: &str| {
        e.split("cannot write ")
            .nth(1)
            .and_then(|r| r.split(':').next())
            .map_or("?".into(), |p| {
                Path::new(p)
                    .file_name()
                    .unwrap()
                    .to_string_lossy()
                    .into_owned()
            })
    };

    // 1. RLIMIT_FSIZE (any user): no file may grow past 32 KiB (`ulimit -f` counts
    // 512-byte blocks in sh); a checkpoint here is ~60 KiB, the log and genomes less.
    let run = root.join("fsize");
    let (s, e) = run_to_end(command(&run, FIRST), &err);
    assert!(s.success(), "{e}");
    let before = checkpoints(&run);
    let mut c = Command::new("sh");
    let resume = format!(
        "trap '' XFSZ; ulimit -f 64; exec \"{BIN}\" train --resume \"{}\" --generations {ALL}",
        run.display()
    );
    c.args(["-c", &resume]);
    let (s, e) = run_to_end(c, &err);
    assert_eq!(s.code(), Some(1), "{e}");
    assert!(
        e.contains("File too large") && e.contains("checkpoint"),
        "unclear message: {e}"
    );
    assert_eq!(checkpoints(&run), before, "a checkpoint changed");
    assert_eq!(checkpoint_generation(&run), Some(FIRST));
    failed_on.push(format!("{} (fsize)", file_of(&e)));
    let (s, e) = run_to_end(command(&run, ALL), &err);
    assert!(s.success(), "{e}");
    assert_same_run(&run, &want);
    tried += 1;

    // 2. A full tmpfs (root only), with a range of free space left, so that the
    // write fails at different points (log, hall of fame, checkpoint, champion).
    let mnt = root.join("mnt");
    if let Some(fs_) = Tmpfs::mount(&mnt, "4m") {
        for leave in [0u64, 4, 8, 40, 56, 60, 64, 68, 120].map(|k| k << 10) {
            let run = mnt.join("run");
            let _ = fs::remove_dir_all(&run);
            let _ = fs::remove_file(mnt.join("filler"));
            let (s, e) = run_to_end(command(&run, FIRST), &err);
            assert!(s.success(), "{e}");
            fill(&mnt, leave);
            let (s, e) = run_to_end(command(&run, ALL), &err);
            let at = checkpoint_generation(&run).expect("the checkpoint survives a full disk");
            assert!(at >= FIRST, "checkpoint went back to {at}");
            if !s.success() {
                assert_eq!(s.code(), Some(1), "{e}");
                assert!(
                    e.contains("No space left on device") && e.contains(&*mnt.to_string_lossy()),
                    "unclear message: {e}"
                );
                failed_on.push(format!("{} ({} KiB free)", file_of(&e), leave >> 10));
            }
            fs::remove_file(mnt.join("filler")).unwrap();
            let (s, e) = run_to_end(command(&run, ALL), &err);
            assert!(s.success(), "resume after freeing space failed: {e}");
            assert_same_run(&run, &want);
            tried += 1;
        }
        drop(fs_);
    }
    eprintln!(
        "full disk: {tried} runs, {} failed writing {failed_on:?}; no checkpoint lost, all resumed to the same champion",
        failed_on.len()
    );
    fs::remove_dir_all(&root).unwrap();
}

#[test]
fn read_only_out_dir_is_a_clear_error_and_loses_no_checkpoint() {
    const FIRST: u64 = 3;
    const ALL: u64 = 6;
    let root = tmp("ro");
    let want = root.join("reference");
    uninterrupted(&want, ALL, &root.join("reference.err"));
    let err = root.join("err");
    let mnt = root.join("mnt");
    // Root ignores file modes: a read-only tmpfs instead; others: chmod a-w.
    let tmpfs = if is_root() {
        match Tmpfs::mount(&mnt, "16m") {
            Some(t) => Some(t),
            None => return,
        }
    } else {
        fs::create_dir_all(&mnt).unwrap();
        None
    };
    let run = mnt.join("run");
    let (s, e) = run_to_end(command(&run, FIRST), &err);
    assert!(s.success(), "{e}");
    let before = checkpoints(&run);
    let set_read_only = |ro: bool| {
        if let Some(t) = &tmpfs {
            t.remount(if ro { "ro" } else { "rw" });
        } else {
            let mode = if ro { "a-w" } else { "u+w" };
            assert!(Command::new("chmod")
                .args(["-R", mode])
                .arg(&mnt)
                .status()
                .unwrap()
                .success());
        }
    };
    set_read_only(true);
    // Resuming into it, and a new run inside it.
    let (s, e) = run_to_end(command(&run, ALL), &err);
    assert_eq!(s.code(), Some(1), "{e}");
    assert!(
        (e.contains("Read-only file system") || e.contains("Permission denied"))
            && e.contains(&*run.to_string_lossy()),
        "unclear message: {e}"
    );
    let new_run = mnt.join("new");
    let (s, e2) = run_to_end(command(&new_run, ALL), &err);
    assert_eq!(s.code(), Some(1), "{e2}");
    assert!(e2.contains(&*new_run.to_string_lossy()), "{e2}");
    assert_eq!(checkpoints(&run), before, "a checkpoint changed");
    set_read_only(false);
    let (s, e3) = run_to_end(command(&run, ALL), &err);
    assert!(s.success(), "{e3}");
    assert_same_run(&run, &want);
    eprintln!(
        "read-only: resume refused with `{}`, a new run with `{}`",
        e.trim(),
        e2.trim()
    );
    drop(tmpfs);
    fs::remove_dir_all(&root).unwrap();
}
