//! Under a memory limit the simulator gives errors, never an abort (issue 15, item 4).
//!
//! Each test re-runs this test binary as a child under `ulimit -v` (2 GiB of
//! address space, like the attack) and checks that the child ends normally
//! with a clear error: a batch of a million matches is `OutOfMemory` (it
//! aborted with `memory allocation of 88 bytes failed` before), and gzip
//! bombs are refused replays (a 261 KB bomb aborted with an 8 GiB allocation).
//! A counting allocator also checks that the up-front bound of a batch
//! ([`bytes_per_match`]) covers what its matches really take.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::process::Command;
use std::sync::atomic::{AtomicIsize, Ordering};

use sos_soccer::batch::{bytes_per_match, BatchError};
use sos_soccer::{MatchBatch, MatchConfig, Replay, ReplayError, ACTION_SIZE};

/// Counts the bytes live on the heap and their peak.
struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);
static PEAK: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now =
                LIVE.fetch_add(layout.size() as isize, Ordering::Relaxed) + layout.size() as isize;
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The tests of this file one at a time: the allocation counter is global.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// 2 GiB of address space, in the KiB `ulimit -v` takes.
const LIMIT_KIB: u64 = 2 << 20;

/// Runs `case` of this binary in a child under the memory limit; returns its stdout.
fn in_child(case: &str, arg: &str) -> String {
    let exe = std::env::current_exe().unwrap();
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {LIMIT_KIB} && exec \"$0\" --exact child --nocapture --test-threads 1"
        ))
        .arg(&exe)
        .env("SOS_MEMORY_CHILD", case)
        .env("SOS_MEMORY_ARG", arg)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{case} under a {LIMIT_KIB} KiB limit ended with {:?}:\n{stdout}\n{stderr}",
        out.status
    );
    assert!(stdout.contains("CHILD OK"), "{stdout}\n{stderr}");
    stdout
}

/// The child's side: does one case under the limit and prints what happened.
#[test]
fn child() {
    let Ok(case) = std::env::var("SOS_MEMORY_CHILD") else {
        return; // run as the parent's helper only
    };
    let arg = std::env::var("SOS_MEMORY_ARG").unwrap_or_default();
    match case.as_str() {
        "batch" => {
            let seeds = vec![7u64; 1_000_000];
            match MatchBatch::new(MatchConfig::default(), &seeds) {
                Err(e @ BatchError::OutOfMemory { .. }) => println!("ERROR {e}"),
                Err(e) => panic!("another error: {e}"),
                Ok(_) => panic!("a million matches fit in 2 GiB?"),
            }
            // The refused batch left room: a small one still plays.
            let mut small = MatchBatch::new(MatchConfig::default(), &[1, 2, 3]).unwrap();
            let actions = vec![50.0; 3 * 22 * ACTION_SIZE];
            for _ in 0..300 {
                small.step(&actions).unwrap();
            }
            assert!(small.over().iter().all(|&o| o));
        }
        "replay" => match Replay::load(&arg) {
            Ok(_) => panic!("a bomb was read as a replay"),
            Err(e) => println!("ERROR {e}"),
        },
        other => panic!("unknown case {other}"),
    }
    println!("CHILD OK");
}

#[test]
fn a_million_matches_under_2_gib_are_an_out_of_memory_error() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let out = in_child("batch", "");
    assert!(
        out.contains("ERROR not enough memory for 1000000 matches of 22 players"),
        "{out}"
    );
}

/// A gzip file of `prefix`, then `filler` repeated to `total` bytes, then `suffix`:
/// concatenated gzip members (one per MiB of filler, compressed once), which a
/// gzip reader inflates as one stream.
fn gzip_bomb(prefix: &str, filler: &[u8], total: usize, suffix: &str) -> Vec<u8> {
    let gz = |data: &[u8]| {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        enc.write_all(data).unwrap();
        enc.finish().unwrap()
    };
    let block: Vec<u8> = filler.iter().copied().cycle().take(1 << 20).collect();
    let member = gz(&block);
    let mut out = gz(prefix.as_bytes());
    for _ in 0..total >> 20 {
        out.extend_from_slice(&member);
    }
    out.extend_from_slice(&gz(suffix.as_bytes()));
    out
}

/// The start of a valid replay's JSON up to (and with) `key`, for bombs inside a real header.
fn header_until(key: &str) -> String {
    let r = Replay::play(
        MatchConfig {
            max_cycles: 5,
            ..MatchConfig::default()
        },
        1,
        |_, a| a.fill(20.0),
    )
    .unwrap();
    let json = r.to_json();
    let at = json.find(&format!("\"{key}\":")).unwrap();
    json[..at + key.len() + 3].to_string()
}

#[test]
fn gzip_bombs_under_2_gib_are_refused_replays() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("sos-bombs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Each inflates to 4 GiB or more; the compressed files are a few MB.
    let gib = 1usize << 30;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        // The attack: an array of zeros.
        (
            "zeros",
            gzip_bomb("[", b"0,", 4 * gib, "0]"),
            "the JSON is not an object",
        ),
        // Inside a valid header: one frame row of zeros without end.
        (
            "row",
            gzip_bomb(
                &format!("{}[[", header_until("players")),
                b"0,",
                4 * gib,
                "0]]",
            ),
            "frames.players",
        ),
        // Spaces after the config: more bytes than the whole game can take.
        (
            "spaces",
            gzip_bomb(&header_until("cycles"), b" ", 4 * gib, "5}"),
            "replay refused: ",
        ),
        // One endless label.
        (
            "string",
            gzip_bomb(
                "{\"format\":\"sos-soccer-replay\",\"version\":2,\"meta\":{\"a\":\"",
                b"x",
                4 * gib,
                "\"}}",
            ),
            "a JSON string of more than",
        ),
        // Events without end.
        (
            "events",
            gzip_bomb(
                &format!("{}[", header_until("events")),
                b"{\"kind\":\"out\",\"cycle\":1},",
                4 * gib,
                "{\"kind\":\"out\",\"cycle\":1}]",
            ),
            "events",
        ),
    ];
    for (name, bytes, want) in cases {
        assert!(bytes.len() < 32 << 20, "{name}: {} bytes", bytes.len());
        // In this process first (no limit needed to see the error).
        let e = Replay::from_bytes(&bytes).unwrap_err();
        assert!(e.to_string().contains(want), "{name}: {e}");
        assert!(
            matches!(
                e,
                ReplayError::TooLarge(_) | ReplayError::NotAReplay(_) | ReplayError::Damaged(_)
            ),
            "{name}: {e:?}"
        );
        let path = dir.join(format!("{name}.replay.json.gz"));
        std::fs::write(&path, &bytes).unwrap();
        let out = in_child("replay", path.to_str().unwrap());
        assert!(out.contains(want), "{name} under the limit: {out}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_bound_of_a_batch_covers_what_its_matches_take() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for config in [
        MatchConfig::default(),
        MatchConfig {
            players_per_team: 30,
            fitness: sos_soccer::FitnessConfig {
                coverage_grid: 64,
                ..Default::default()
            },
            ..MatchConfig::default()
        },
        MatchConfig {
            players_per_team: 1,
            ..MatchConfig::default()
        },
    ] {
        // Start rayon's pool first: its threads are not the batch's.
        let mut warm = MatchBatch::new(MatchConfig::default(), &[1, 2]).unwrap();
        warm.step(&vec![0.0; 2 * 22 * ACTION_SIZE]).unwrap();
        drop(warm);
        let n = 200;
        let seeds: Vec<u64> = (0..n as u64).collect();
        let players = config.num_players();
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let mut batch = MatchBatch::new(config.clone(), &seeds).unwrap();
        // Play whole games, everyone chasing and kicking: the scratch vectors grow.
        let mut actions = vec![0.0f32; n * players * ACTION_SIZE];
        while !batch.over().iter().all(|&o| o) {
            for (i, a) in actions.chunks_exact_mut(ACTION_SIZE).enumerate() {
                let o = &batch.observations()[i * 13..];
                a.copy_from_slice(&[100.0, o[1], 100.0, o[12]]);
            }
            batch.step(&actions).unwrap();
        }
        let held = (LIVE.load(Ordering::Relaxed) - before) as usize;
        drop(batch);
        let bound = bytes_per_match(&config) * n;
        // The probe of `bound` bytes is the peak while the batch is made; what the
        // batch holds after whole games stays under the bound, and near it.
        assert!(
            held <= bound,
            "{players} players: holds {held} > bound {bound}"
        );
        assert!(
            held * 2 > bound,
            "{players} players: holds {held}, the bound {bound} is loose"
        );
    }
}
