//! `gepbot sample`: scores random chromosomes drawn as the config's initial population is
//! drawn, and says how often chance alone reaches the success predicate.

use crate::cli::SampleArgs;
use gepbot::evolution::{EvolveRequest, planned};
use gepbot::sampling::sample;

/// Runs the command.
pub fn run(a: SampleArgs) -> anyhow::Result<()> {
    // the config and its overrides resolved as `evolve` resolves them
    let request = EvolveRequest {
        config: Some(a.config.clone()),
        head: a.head,
        world: a.world.clone(),
        sets: a.sets.clone(),
        ..EvolveRequest::default()
    };
    let (c, exp) = planned(&request)?;
    let s = sample(
        &exp,
        &a.config.display().to_string(),
        a.count,
        a.seed.unwrap_or(c.seed),
    )?;
    if a.json {
        println!("{}", gepbot::output::json(&s)?);
    } else {
        println!(
            "{}: {} random chromosomes (init {}) in {}: {} reach the predicate {} ({:.4}%); a population of {} holds one with probability {:.3}; {} score above 0; mean {:.1}, best {}",
            gepbot::output::terminal(&s.config),
            s.count,
            s.init,
            gepbot::output::terminal(&s.world),
            s.solved,
            s.success,
            100.0 * s.share,
            exp.engine.population,
            s.population_chance,
            s.positive,
            s.mean,
            s.best
        );
        if let Some(g) = &s.gene_use {
            let shares: Vec<String> = g
                .shares
                .iter()
                .enumerate()
                .map(|(k, x)| format!("gene {} {:.1}%", k + 1, 100.0 * x))
                .collect();
            println!(
                "the move comes from {} of the (chromosome, sensor mask) cases; one gene drives every mask in {:.1}% of the chromosomes",
                shares.join(", "),
                100.0 * g.single_gene
            );
        }
    }
    Ok(())
}
