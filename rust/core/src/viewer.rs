//! The web replay viewer: one self-contained HTML file per replay.
//!
//! The page (`viewer.html`, compiled in) has its script and style inline and
//! the replay's frames embedded as JSON, so it opens from disk in any browser
//! with no network and no build step: play, pause, scrub, speed, score, clock,
//! player numbers and a ball trail. `#cycle=N` in the URL opens it at a cycle;
//! `window.viewerState` holds the state shown (for tests and scripts).

use std::path::Path;

use serde_json::json;

use crate::replay::{write_atomic, Replay, ReplayError};

const TEMPLATE: &str = include_str!("viewer.html");
const SLOT: &str = "__REPLAY_DATA__";

/// What the page needs of a replay: everything but the actions and hashes.
fn page_data(replay: &Replay) -> serde_json::Value {
    let c = &replay.config;
    json!({
        "format": replay.format,
        "version": replay.version,
        "meta": replay.meta,
        "config": {
            "field": c.field,
            "players_per_team": c.players_per_team,
            "away_players_per_team": c.team_sizes()[1],
            "max_cycles": c.max_cycles,
            "cycle_ms": c.cycle_ms,
        },
        // A string: JavaScript numbers lose u64 seeds above 2^53.
        "seed": replay.seed.to_string(),
        "cycles": replay.cycles,
        "frames": {
            "pos_scale": replay.frames.pos_scale,
            "dir_scale": replay.frames.dir_scale,
            "players": replay.frames.players,
            "ball": replay.frames.ball,
            "score": replay.frames.score,
        },
        "events": replay.events,
        "result": replay.result,
    })
}

/// The viewer page for `replay`, as one HTML string.
pub fn html_string(replay: &Replay) -> String {
    // `<` only occurs inside JSON strings, where \u003c means the same; this
    // keeps a label like "</script>" from ending the data block.
    let data = page_data(replay).to_string().replace('<', "\\u003c");
    TEMPLATE.replacen(SLOT, &data, 1)
}

/// Writes the viewer page for `replay` to `path` (replaced atomically).
pub fn write_html(replay: &Replay, path: impl AsRef<Path>) -> Result<(), ReplayError> {
    write_atomic(path.as_ref(), html_string(replay).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MatchConfig, ACTION_SIZE};

    #[test]
    fn page_embeds_the_frames_and_is_self_contained() {
        let config = MatchConfig {
            max_cycles: 15,
            ..MatchConfig::default()
        };
        let mut replay = Replay::play(config, 3, |_, a| a.fill(40.0)).unwrap();
        replay.meta.insert("home".into(), "</script><b>x".into());
        let html = html_string(&replay);
        assert_eq!(html.matches(SLOT).count(), 0);
        assert_eq!(
            html.matches("</script>").count(),
            TEMPLATE.matches("</script>").count()
        );
        assert!(
            !html.contains("http://") && !html.contains("https://"),
            "no network"
        );
        let start = html.find("type=\"application/json\">").unwrap() + 24;
        let end = start + html[start..].find("</script>").unwrap();
        let data: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
        assert_eq!(data["meta"]["home"], "</script><b>x");
        assert_eq!(data["frames"]["players"].as_array().unwrap().len(), 16);
        assert_eq!(
            data["frames"]["players"][0].as_array().unwrap().len(),
            replay.config.num_players() * 3
        );
        assert!(data.get("actions").is_none());
        let _ = ACTION_SIZE;
    }
}
