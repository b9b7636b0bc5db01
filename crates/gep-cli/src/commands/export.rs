//! `gepbot export`: a recorded controller as standalone code, with optional test vectors.

use std::path::Path;

use anyhow::anyhow;
use gep_core::{LinkerPrograms, Phenotype};

use crate::cli::ExportArgs;
use crate::codegen::{Provenance, export, vectors};
use crate::config::Config;
use crate::experiment::resolve;
use gep_runfile::RunFile;
use gep_runfile::files;

/// Runs the command.
pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    for out in a.out.iter().chain(&a.vectors) {
        files::check_new(out, &[&a.file], a.force)?;
    }
    let file = RunFile::read(&a.file)?;
    let config = Config::parse(&file.config.config).map_err(|e| {
        anyhow!(
            "{}: the recorded config does not parse: {e}",
            a.file.display()
        )
    })?;
    let exp = resolve(&config, Path::new("."))
        .map_err(|e| anyhow!("{}: recorded config: {e}", a.file.display()))?;
    let run = file.run(a.run)?;
    let best = match a.generation {
        Some(g) => run.best.iter().find(|b| b.generation == g),
        None => run.best.last(),
    }
    .ok_or_else(|| {
        anyhow!(
            "--generation: run {} has no such generation recorded",
            a.run
        )
    })?;
    let p = Phenotype::express(
        &exp.genome,
        &LinkerPrograms::new(&exp.genome),
        &best.chromosome,
    );
    let why = Provenance {
        source: format!(
            "{} run {} generation {}",
            a.file.display(),
            a.run,
            best.generation
        ),
        seed: run.seed,
        fitness: best.fitness,
        expression: best.expression.clone(),
    };
    let code = export(&exp.task, &p, a.lang, &why, a.main)?;
    match &a.out {
        Some(out) => files::write_new(out, code.as_bytes(), &[&a.file], a.force)?,
        None => print!("{code}"),
    }
    if let Some(v) = &a.vectors {
        files::write_new(
            v,
            vectors(&exp.task, &p, 1000).as_bytes(),
            &[&a.file],
            a.force,
        )?;
    }
    Ok(())
}
