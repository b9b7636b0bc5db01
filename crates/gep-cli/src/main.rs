//! `gepbot`: the command-line tool over gep-core and gep-sim.

use clap::Parser;

/// Evolve robot controllers with Gene Expression Programming.
#[derive(Parser)]
#[command(name = "gepbot", version, about)]
struct Cli {}

fn main() {
    let _ = Cli::parse();
}
