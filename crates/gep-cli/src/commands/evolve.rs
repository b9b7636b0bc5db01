//! `gepbot evolve`: the flags as a request to [`gepbot::evolution`].

use super::Outcome;
use crate::cli::EvolveArgs;
use gepbot::evolution::{EvolveRequest, evolve};

/// Runs the command.
pub fn run(a: EvolveArgs) -> anyhow::Result<Outcome> {
    evolve(request(a)?, None)
}

/// The request the flags make.
fn request(a: EvolveArgs) -> anyhow::Result<EvolveRequest> {
    Ok(EvolveRequest {
        config: a.config,
        runs: a.runs,
        seed: a.seed,
        threads: a.threads,
        generations: a.generations,
        population: a.population,
        head: a.head,
        world: a.world,
        shard: a.shard.as_deref().map(str::parse).transpose()?,
        resume: a.resume,
        sets: a.sets,
        out: a.out,
        force: a.force,
        quiet: a.quiet,
        live: a.live,
        continue_hint: true,
    })
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use clap::Parser;

    use super::*;
    use crate::cli::{Cli, Command};
    use gepbot::reproduction::plan::plan;

    /// The words a Slurm script runs for a run set ask for the very evolution the study runs
    /// in process: the two are written separately and must not drift apart.
    #[test]
    fn a_run_sets_words_make_its_request() {
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        for scale in [1.0, 0.05] {
            for set in plan(&configs, scale).unwrap().sets {
                let out = PathBuf::from("runs/x.mcap");
                let mut words = vec!["gepbot".to_string(), "evolve".into(), "--quiet".into()];
                words.extend(set.evolve_words(&configs));
                words.extend(["--out".into(), "runs/x.mcap".into()]);
                let Command::Evolve(args) = Cli::try_parse_from(&words).unwrap().command else {
                    panic!("{}: not an evolve command", set.name);
                };
                let got = format!("{:?}", request(args).unwrap());
                let want = format!("{:?}", set.evolve_request(&configs, out));
                assert_eq!(got, want, "{}", set.name);
            }
        }
    }
}
