//! `gepbot export`: a recorded controller as standalone code, with optional test vectors; a
//! co-evolved team's controllers, one file per role.

use std::path::Path;

use gep_core::{LinkerPrograms, Phenotype};

use crate::cli::ExportArgs;
use gep_runfile::files;
use gepbot::codegen::{Provenance, export, export_network, network_vectors, vectors};
use gepbot::controller::Controller;

/// Runs the command.
pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    if let (Some(k), Some(dir)) = (a.team, &a.out) {
        return team(&a, k, dir);
    }
    let outputs = files::given(&[
        ("--out", a.out.as_deref()),
        ("--vectors", a.vectors.as_deref()),
    ]);
    files::check_distinct(&outputs)?;
    for (_, out) in &outputs {
        files::check_new(out, &[&a.file], a.force)?;
    }
    let c = Controller::recorded(&a.file, a.run, a.generation)?;
    for note in c.damage_notes() {
        eprintln!("{note}");
    }
    let network = c.network();
    let role = match c.role {
        Some(r) => format!(
            " (role {} of co-evolved team-run {})",
            r + 1,
            gepbot::coevolve::team_of(a.run, c.exp.roles()).0
        ),
        None => String::new(),
    };
    let why = Provenance {
        source: format!(
            "{} run {}{role} generation {}",
            a.file.display(),
            a.run,
            c.best.generation
        ),
        seed: c.seed,
        fitness: c.best.fitness,
        expression: c.best.expression.clone(),
    };
    // a network (kind = "neural"): its weights as constants and its forward pass
    let (code, text) = match &network {
        Some(net) => (
            export_network(&c.exp.task, net, a.lang, &why, a.main),
            a.vectors
                .as_ref()
                .map(|_| network_vectors(&c.exp.task, net, 1000)),
        ),
        None => {
            let p = c.phenotype();
            (
                export(&c.exp.task, &p, a.lang, &why, a.main)?,
                a.vectors.as_ref().map(|_| vectors(&c.exp.task, &p, 1000)),
            )
        }
    };
    match &a.out {
        Some(out) => files::write_new(out, code.as_bytes(), &[&a.file], a.force)?,
        None => print!("{code}"),
    }
    if let (Some(v), Some(text)) = (&a.vectors, text) {
        files::write_new(v, text.as_bytes(), &[&a.file], a.force)?;
    }
    Ok(())
}

/// Every role's controller of the team co-evolved team-run `k` ended with, as
/// `dir/role<i>.<ext>`.
fn team(a: &ExportArgs, k: usize, dir: &Path) -> anyhow::Result<()> {
    let c = Controller::recorded_team(&a.file, k)?;
    for note in c.damage_notes() {
        eprintln!("{note}");
    }
    let paths: Vec<_> = (1..=c.members.len())
        .map(|i| dir.join(format!("role{i}.{}", a.lang.extension())))
        .collect();
    for p in &paths {
        files::check_new(p, &[&a.file], a.force)?;
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", dir.display()))?;
    let genome = &c.exp.genome;
    let linkers = LinkerPrograms::new(genome);
    for (i, (m, path)) in c.members.iter().zip(&paths).enumerate() {
        let p = Phenotype::express(genome, &linkers, m);
        let why = Provenance {
            source: format!(
                "{} team-run {k}, role {} of {} (generation {}; the team scored {} together)",
                a.file.display(),
                i + 1,
                c.members.len(),
                c.best.generation,
                c.best.fitness
            ),
            seed: c.seed,
            fitness: c.best.fitness,
            expression: p.expression(genome.alphabet()),
        };
        let code = export(&c.exp.task, &p, a.lang, &why, a.main)?;
        files::write_new(path, code.as_bytes(), &[&a.file], a.force)?;
    }
    println!(
        "team-run {k}: {} controllers in {}",
        paths.len(),
        gepbot::output::terminal_path(dir)
    );
    Ok(())
}
