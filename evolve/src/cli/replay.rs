//! `sos-evolve replay FILE`: re-simulate a replay bit for bit, write the viewer.

use super::args::ReplayArgs;
use super::print::outln;

pub(super) fn replay(a: &ReplayArgs) -> Result<i32, String> {
    let replay = sos_soccer::Replay::load(&a.file).map_err(|e| e.to_string())?;
    let report = replay.verify().map_err(|e| e.to_string())?;
    outln!(
        "{}: {} cycles, score {} : {}, {} events; re-simulated bit for bit",
        a.file.display(),
        report.cycles,
        report.score[0],
        report.score[1],
        report.events
    );
    if let Some(out) = &a.html {
        sos_soccer::viewer::write_html(&replay, out).map_err(|e| e.to_string())?;
        outln!("viewer: {}", out.display());
    }
    Ok(0)
}
