//! The bot ladder's round robin: every pair of scripted teams, both sides,
//! seeds 0..N (noise on, 1 m start jitter), as wins-draws-losses and goals.
//!
//! `cargo run --release -p sos-soccer --example bot_ladder -- 20`

use sos_soccer::{play, Bot, BotKind, Match, MatchConfig};

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let config = MatchConfig {
        noise: true,
        start_jitter: 1.0,
        ..Default::default()
    };
    let mut game = Match::new(config.clone(), 0).expect("the default config is valid");
    println!(
        "row team against column team: W-D-L goals for:against over {} games",
        2 * seeds
    );
    let mut header = format!("{:>10}", "team");
    for b in BotKind::ALL {
        header += &format!(" | {:<16}", b.name());
    }
    println!("{}", header.trim_end());
    for a in BotKind::ALL {
        let mut line = format!("{:>10}", a.name());
        for b in BotKind::ALL {
            let (mut w, mut d, mut l, mut gf, mut ga) = (0, 0, 0, 0, 0);
            for seed in 0..seeds {
                for a_home in [true, false] {
                    let (mut x, mut y) = (Bot::new(a, &config), Bot::new(b, &config));
                    let r = if a_home {
                        play(&mut game, &mut x, &mut y, seed)
                    } else {
                        play(&mut game, &mut y, &mut x, seed)
                    }
                    .expect("bots always act");
                    let side = usize::from(!a_home);
                    gf += r.score[side];
                    ga += r.score[1 - side];
                    match r.winner() {
                        None => d += 1,
                        Some(s) if s == side => w += 1,
                        Some(_) => l += 1,
                    }
                }
            }
            line += &format!(" | {w:>2}-{d:>2}-{l:<2} {gf:>3}:{ga:<3}");
        }
        println!("{}", line.trim_end());
    }
}
