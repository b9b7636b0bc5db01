//! `gepbot export`: a recorded controller as standalone code, with optional test vectors.

use crate::cli::ExportArgs;
use crate::codegen::{Provenance, export, vectors};
use crate::controller::Controller;
use gep_runfile::files;

/// Runs the command.
pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    for out in a.out.iter().chain(&a.vectors) {
        files::check_new(out, &[&a.file], a.force)?;
    }
    let c = Controller::recorded(&a.file, a.run, a.generation)?;
    for note in c.damage_notes() {
        eprintln!("{note}");
    }
    let p = c.phenotype();
    let why = Provenance {
        source: format!(
            "{} run {} generation {}",
            a.file.display(),
            a.run,
            c.best.generation
        ),
        seed: c.seed,
        fitness: c.best.fitness,
        expression: c.best.expression.clone(),
    };
    let code = export(&c.exp.task, &p, a.lang, &why, a.main)?;
    match &a.out {
        Some(out) => files::write_new(out, code.as_bytes(), &[&a.file], a.force)?,
        None => print!("{code}"),
    }
    if let Some(v) = &a.vectors {
        let text = vectors(&c.exp.task, &p, 1000);
        files::write_new(v, text.as_bytes(), &[&a.file], a.force)?;
    }
    Ok(())
}
