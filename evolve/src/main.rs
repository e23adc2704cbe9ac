//! The `sos-evolve` command; everything lives in [`sos_evolve::run_cli`].
fn main() {
    std::process::exit(sos_evolve::run_cli(std::env::args_os()));
}
