//! `gepbot generalize`: every controller of the final populations tested in another world,
//! with the study's generalization statistics.

use crate::cli::GeneralizeArgs;
use gepbot::analysis::generalization::{Conditions, GeneralizeRequest};
use gepbot::output::terminal;

/// `r` with 3 decimals, or "undefined".
fn defined(r: Option<f64>) -> String {
    r.filter(|r| r.is_finite())
        .map_or("undefined".to_string(), |r| format!("{r:.3}"))
}

/// Runs the command.
pub fn run(a: GeneralizeArgs) -> anyhow::Result<()> {
    let report = GeneralizeRequest {
        files: vec![a.file.clone()],
        world: a.world.clone(),
        threshold: a.threshold,
        conditions: Conditions::from_flags(a.noise.as_deref(), a.dynamic)?,
    }
    .run()?;
    for note in &report.notes {
        eprintln!("gepbot: {}", terminal(note));
    }
    for note in &report.incomplete {
        eprintln!("gepbot: partial: {}", terminal(note));
    }
    let threshold = report.threshold;
    if a.json {
        println!("{}", gepbot::output::sorted_json(&report)?);
        return Ok(());
    }
    let p = &report.final_population;
    let (tested, size) = match report.controllers {
        Some(_) => ("best networks, one a run", "weights"),
        None => ("controllers of the final populations", "phenotype length"),
    };
    println!(
        "{} → {}: {} {tested}; test mean {:.2} (train {:.2}); share ≥ {threshold}: {:.3}; r = {}",
        terminal(&report.train_world),
        terminal(&report.test_world),
        p.count,
        p.test_mean,
        p.train_mean,
        p.share_at_threshold,
        defined(p.correlation)
    );
    if let Some(f) = &report.test_vs_train_poly4 {
        println!(
            "4th-order fit of test on train fitness: R² = {}",
            defined(Some(f.r_squared))
        );
    }
    for (len, s) in &report.successful_unique_by_length {
        println!(
            "  successful, {size} {len}: {} unique; test mean {:.2} ± {:.2}; share ≥ threshold {:.3}",
            s.count, s.test_mean, s.test_sd, s.share_at_threshold
        );
    }
    // the populations of incomplete runs are not in the numbers above
    for note in &report.incomplete {
        println!("PARTIAL: {}", terminal(note));
    }
    Ok(())
}
