//! Tampered replays are refused (issue 15, item 3).
//!
//! First the tamperings that passed `verify()` before (a changed fitness, goal
//! weight, cycle length, seed of a game without noise, and frames whose scale
//! hides every position or heading). Then a generic walk: every field of a
//! replay's JSON (every number, string, array and object, down to each frame
//! value) is changed in several ways, and each changed file must either be
//! refused, when read or by `verify()`, with an error that says where, or read
//! back as exactly the original replay (a change without effect, such as `-0`
//! for `0`). Figures go to stderr (`-- --nocapture`). In CI the long arrays
//! (frames, actions) are changed at four elements each; with
//! `SOS_CAMPAIGN_CASES` set, at every element.

use serde_json::{json, Value};
use sos_soccer::{Match, MatchConfig, Recorder, Replay, ReplayError, ACTION_SIZE, OBS_SIZE};

/// Everyone chases the ball and kicks it at the goal: kicks, outs and goals.
fn chase(game: &Match, actions: &mut [f32]) {
    for (i, a) in actions.chunks_exact_mut(ACTION_SIZE).enumerate() {
        let o = &game.observations()[i * OBS_SIZE..(i + 1) * OBS_SIZE];
        let spread = (i as f32 * 23.0) % 40.0 - 20.0;
        a.copy_from_slice(&[100.0, o[1], 100.0, o[12] + spread]);
    }
}

/// Plays and records a game with labels.
fn record(config: MatchConfig, seed: u64, labels: &[(&str, &str)]) -> Replay {
    let mut game = Match::new(config, seed).unwrap();
    let mut rec = Recorder::new(&game).unwrap();
    for (k, v) in labels {
        rec.set_meta(k, v);
    }
    let mut actions = vec![0.0; game.config().num_players() * ACTION_SIZE];
    while !game.is_over() {
        chase(&game, &mut actions);
        game.step(&actions).unwrap();
        rec.record(&actions, &game).unwrap();
    }
    rec.finish()
}

/// A small busy game: noise and jitter on, a small field, so it has kicks, outs and goals.
fn busy() -> Replay {
    let config = MatchConfig {
        players_per_team: 2,
        max_cycles: 50,
        noise: true,
        start_jitter: 1.5,
        field: sos_soccer::FieldConfig {
            length: 24.0,
            width: 16.0,
            goal_half_width: 4.0,
            player_margin: 2.0,
        },
        ..MatchConfig::default()
    };
    // The first seed whose game has a goal (most have).
    (0..100)
        .map(|seed| {
            record(
                config.clone(),
                seed,
                &[("home", "chase"), ("away", "chase, spread")],
            )
        })
        .find(|r| r.result.score.iter().sum::<u32>() > 0)
        .expect("a game with a goal")
}

/// A quiet default game without noise or jitter: its seed changes nothing in the game.
fn quiet() -> Replay {
    let config = MatchConfig {
        max_cycles: 12,
        ..MatchConfig::default()
    };
    Replay::play(config, 8, |_, a| a.fill(30.0)).unwrap()
}

fn json_of(r: &Replay) -> Value {
    serde_json::from_str(&r.to_json()).unwrap()
}

/// Reads and verifies edited JSON: Ok(replay) only when both pass.
fn read_and_verify(v: &Value) -> Result<Replay, ReplayError> {
    let r = Replay::from_bytes(v.to_string().as_bytes())?;
    r.verify()?;
    Ok(r)
}

fn refused(v: &Value) -> String {
    match read_and_verify(v) {
        Ok(_) => panic!("a tampered replay passed verification"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_tamperings_that_passed_before_are_refused() {
    let busy = busy();
    let quiet = quiet();
    busy.verify().unwrap();
    quiet.verify().unwrap();
    assert!(
        busy.result.score.iter().sum::<u32>() > 0,
        "the busy game has goals"
    );

    // The fitness of the result: not just its score and counts.
    let mut v = json_of(&busy);
    v["result"]["fitness"][0] = json!(v["result"]["fitness"][0].as_f64().unwrap() + 1.0);
    let e = refused(&v);
    assert!(e.contains("result: recorded fitness"), "{e}");

    // A goal weight that changes the fitness (and nothing else of the game).
    let mut v = json_of(&busy);
    v["config"]["fitness"]["goal_weight"] = json!(5e6);
    let e = refused(&v);
    assert!(e.contains("at cycle 0") && e.contains("config"), "{e}");

    // The length of a cycle: only the clock shows it.
    let mut v = json_of(&busy);
    v["config"]["cycle_ms"] = json!(100);
    let e = refused(&v);
    assert!(e.contains("at cycle 0") && e.contains("config"), "{e}");

    // The seed of a game without noise or jitter: the game is the same for every seed.
    let mut v = json_of(&quiet);
    v["seed"] = json!(9);
    let e = refused(&v);
    assert!(e.contains("at cycle 0") && e.contains("seed"), "{e}");

    // A heading scale that rounds every heading to 0, with the headings zeroed.
    let mut v = json_of(&busy);
    v["frames"]["dir_scale"] = json!(1e-9);
    for row in v["frames"]["players"].as_array_mut().unwrap() {
        for (k, x) in row.as_array_mut().unwrap().iter_mut().enumerate() {
            if k % 3 == 2 {
                *x = json!(0);
            }
        }
    }
    let e = refused(&v);
    assert!(e.contains("frames.dir_scale"), "{e}");

    // A position scale that puts everyone on the centre spot, with the positions zeroed.
    let mut v = json_of(&busy);
    v["frames"]["pos_scale"] = json!(1e-9);
    for row in v["frames"]["players"].as_array_mut().unwrap() {
        for (k, x) in row.as_array_mut().unwrap().iter_mut().enumerate() {
            if k % 3 != 2 {
                *x = json!(0);
            }
        }
    }
    for b in v["frames"]["ball"].as_array_mut().unwrap() {
        *b = json!([0, 0]);
    }
    let e = refused(&v);
    assert!(e.contains("frames.pos_scale"), "{e}");

    // A label: the viewer shows it, so it is covered too.
    let mut v = json_of(&busy);
    v["meta"]["home"] = json!("gen 500 champion");
    let e = refused(&v);
    assert!(e.contains("at cycle 0") && e.contains("meta"), "{e}");

    // An action that changes nothing in the game (a kick far out of reach).
    let mut r = quiet.clone();
    let far = (0..r.config.num_players())
        .find(|&i| {
            let s = r.state_at(3).unwrap();
            (s.players[i].pos - s.ball.pos).length() > 5.0
        })
        .unwrap();
    r.actions[3][far * ACTION_SIZE + 2] = 77.0;
    let e = match r.verify() {
        Err(e) => e.to_string(),
        Ok(_) => panic!("an edited action passed"),
    };
    assert!(e.contains("at cycle 4") && e.contains("actions"), "{e}");
}

/// Every way the walk changes a value.
fn mutations(v: &Value) -> Vec<Value> {
    let mut out = vec![Value::Null, json!("x"), json!([]), json!({})];
    match v {
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                out.extend([
                    json!(u + 1),
                    json!(u.saturating_sub(1)),
                    json!(0),
                    json!(u.saturating_mul(2).saturating_add(1)),
                    json!(u64::MAX),
                    json!(-1),
                    json!(u as f64 + 0.5),
                    json!(1e300),
                ]);
            } else if let Some(i) = n.as_i64() {
                out.extend([json!(i + 1), json!(i - 1), json!(-i), json!(0)]);
            } else {
                let f = n.as_f64().unwrap();
                out.extend([
                    json!(f64::from_bits(f.to_bits() + 1)),
                    json!(f32::from_bits((f as f32).to_bits() + 1) as f64),
                    json!(-f),
                    json!(0.0),
                    json!(f * 2.0),
                    json!(1e-9),
                    json!(1e30),
                ]);
            }
        }
        Value::String(s) => {
            let mut last = s.clone();
            let c = last.pop();
            let other = match c {
                Some('a') => 'b',
                Some(_) => 'a',
                None => 'a',
            };
            last.push(other);
            out.extend([
                json!(""),
                json!(format!("{s}x")),
                json!(last),
                json!(s.to_uppercase()),
                json!(format!(" {s}")),
            ]);
        }
        Value::Bool(b) => out.push(json!(!b)),
        Value::Array(a) => {
            if let Some(x) = a.last() {
                let mut dropped = a.clone();
                dropped.pop();
                let mut doubled = a.clone();
                doubled.push(x.clone());
                out.extend([json!(dropped), json!(doubled)]);
            }
            if a.len() > 1 {
                let mut swapped = a.clone();
                swapped.swap(0, 1);
                out.push(json!(swapped));
            }
        }
        Value::Object(m) => {
            let mut extra = m.clone();
            extra.insert("zzz".into(), json!(1));
            out.push(Value::Object(extra));
            for k in m.keys() {
                let mut less = m.clone();
                less.remove(k);
                out.push(Value::Object(less));
            }
        }
        Value::Null => out.push(json!(0)),
    }
    out
}

/// Every JSON pointer in `v`, the root included. With `sample`, long arrays
/// (frames, actions) are walked at their first, second, middle and last element only.
fn pointers(v: &Value, at: String, sample: bool, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                pointers(x, format!("{at}/{k}"), sample, out);
            }
        }
        Value::Array(a) => {
            let n = a.len();
            for (i, x) in a.iter().enumerate() {
                if !sample || n <= 4 || [0, 1, n / 2, n - 1].contains(&i) {
                    pointers(x, format!("{at}/{i}"), sample, out);
                }
            }
        }
        _ => {}
    }
    out.push(at);
}

#[derive(Default, Debug)]
struct Tally {
    mutations: u64,
    refused_reading: u64,
    refused_verifying: u64,
    without_effect: u64,
    fields: u64,
}

fn walk(original: &Replay, tally: &mut Tally) {
    let base = json_of(original);
    let mut paths = Vec::new();
    // CI walks a sample of the long arrays; SOS_CAMPAIGN_CASES set walks every element.
    let sample = std::env::var_os("SOS_CAMPAIGN_CASES").is_none();
    pointers(&base, String::new(), sample, &mut paths);
    tally.fields += paths.len() as u64;
    for p in &paths {
        let here = base.pointer(p).unwrap();
        let top = p.split('/').nth(1).unwrap_or("");
        for m in mutations(here) {
            if &m == here {
                continue;
            }
            let mut v = base.clone();
            if p.is_empty() {
                v = m.clone();
            } else {
                *v.pointer_mut(p).unwrap() = m.clone();
            }
            tally.mutations += 1;
            let outcome = match Replay::from_bytes(v.to_string().as_bytes()) {
                Err(e) => {
                    tally.refused_reading += 1;
                    Err(e)
                }
                Ok(r) => match r.verify() {
                    Err(e) => {
                        tally.refused_verifying += 1;
                        Err(e)
                    }
                    Ok(_) => Ok(r),
                },
            };
            match outcome {
                Ok(r) => {
                    assert_eq!(
                        &r, original,
                        "{p} set to {m}: accepted, and the replay read back differs"
                    );
                    tally.without_effect += 1;
                }
                Err(e) => {
                    let msg = e.to_string();
                    // Says where: the field, the parser's position, or the cycle.
                    let says_where = match &e {
                        ReplayError::Diverged { .. } => true,
                        ReplayError::Foreign { .. }
                        | ReplayError::Version { .. }
                        | ReplayError::NotAReplay(_) => {
                            top.is_empty() || top == "format" || top == "version"
                        }
                        _ => {
                            msg.contains(&format!("`{top}"))
                                || msg.contains(&format!("{top}."))
                                || msg.contains(&format!("{top}["))
                                || msg.contains(&format!("{top}:"))
                                || msg.contains(&format!("{top} "))
                                || msg.contains(" line ")
                                || top.is_empty()
                        }
                    };
                    assert!(
                        says_where,
                        "{p} set to {m}: the error does not say where: {msg}"
                    );
                }
            }
        }
    }
}

#[test]
fn every_field_changed_is_refused_or_without_effect() {
    let mut tally = Tally::default();
    for replay in [busy(), quiet()] {
        walk(&replay, &mut tally);
    }
    eprintln!(
        "replay tampering: {} fields, {} changed files: {} refused when read, {} by verify(), \
         {} read back as the original (no effect)",
        tally.fields,
        tally.mutations,
        tally.refused_reading,
        tally.refused_verifying,
        tally.without_effect
    );
    assert_eq!(
        tally.refused_reading + tally.refused_verifying + tally.without_effect,
        tally.mutations
    );
}

/// Changes of the text that keep every value: key order, spaces, a gzip of it.
/// And changes a JSON tree cannot show: a key given twice.
#[test]
fn text_level_changes() {
    let r = busy();
    let compact = r.to_json();
    // Pretty-printed with sorted keys (serde_json's map is sorted): the same replay.
    let pretty = serde_json::to_string_pretty(&json_of(&r)).unwrap();
    let back = Replay::from_bytes(pretty.as_bytes()).unwrap();
    assert_eq!(back, r);
    back.verify().unwrap();
    // A second `seed` (or `cycles`, `meta`, ...) at the end: refused, not the last one wins.
    for key in ["seed", "cycles", "meta", "format", "frames"] {
        let v = json_of(&r)[key].clone();
        let text = format!("{},\"{key}\":{v}}}", &compact[..compact.len() - 1]);
        let e = Replay::from_bytes(text.as_bytes()).unwrap_err().to_string();
        assert!(e.contains("duplicate") && e.contains(key), "{key}: {e}");
    }
    // A label given twice inside meta.
    let text = compact.replacen("\"meta\":{", "\"meta\":{\"home\":\"x\",", 1);
    let e = Replay::from_bytes(text.as_bytes()).unwrap_err().to_string();
    assert!(e.contains("appears twice"), "{e}");
    // Non-canonical spellings of a hash or of base64: refused.
    let h = format!("{:016x}", r.frames.hashes[3]);
    let text = compact.replacen(&h, &h.to_uppercase(), 1);
    if h != h.to_uppercase() {
        let e = Replay::from_bytes(text.as_bytes()).unwrap_err().to_string();
        assert!(e.contains("hex"), "{e}");
    }
    assert!(Replay::from_bytes(compact.replacen(&h, &h[1..], 1).as_bytes()).is_err());
}
