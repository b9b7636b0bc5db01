//! `gepbot sample`: scores random chromosomes drawn as the config's initial population is
//! drawn, and says how often chance alone reaches the success predicate.

use anyhow::anyhow;

use crate::cli::SampleArgs;
use crate::config::Config;
use crate::experiment::resolve_file;
use crate::sampling::sample;

/// Runs the command.
pub fn run(a: SampleArgs) -> anyhow::Result<()> {
    let mut c = Config::load_with(&a.config, &a.sets)?;
    if let Some(h) = a.head {
        c.algorithm.head = h;
    }
    if let Some(w) = &a.world {
        c.set_world(w).map_err(|e| anyhow!(e))?;
    }
    let mut flags = Vec::new();
    flags.extend(a.head.map(|h| ("algorithm.head", format!("--head {h}"))));
    flags.extend(
        a.world
            .as_ref()
            .map(|w| ("world.name", format!("--world {w}"))),
    );
    let exp = resolve_file(&c, &a.config, &flags)?;
    let s = sample(
        &exp,
        &a.config.display().to_string(),
        a.count,
        a.seed.unwrap_or(c.seed),
    )?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        println!(
            "{}: {} random chromosomes (init {}) in {}: {} reach the predicate {} ({:.4}%); a population of {} holds one with probability {:.3}; {} score above 0; mean {:.1}, best {}",
            crate::output::terminal(&s.config),
            s.count,
            s.init,
            crate::output::terminal(&s.world),
            s.solved,
            s.success,
            100.0 * s.share,
            exp.engine.population,
            s.population_chance,
            s.positive,
            s.mean,
            s.best
        );
    }
    Ok(())
}
