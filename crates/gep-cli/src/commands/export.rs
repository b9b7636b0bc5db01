//! `gepbot export`: a recorded controller as standalone code, with optional test vectors; a
//! co-evolved team's controllers, one file per role.

use crate::cli::ExportArgs;
use gepbot::codegen::{ExportOf, ExportRequest, Exported};

/// Runs the command.
pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let of = match (a.team, &a.out) {
        (Some(team), Some(dir)) => ExportOf::Team {
            team,
            dir: dir.clone(),
        },
        _ => ExportOf::Run {
            run: a.run,
            generation: a.generation,
            out: a.out.clone(),
            vectors: a.vectors.clone(),
        },
    };
    let request = ExportRequest {
        file: a.file.clone(),
        of,
        lang: a.lang,
        main: a.main,
        force: a.force,
    };
    let exported = request.run_with(|c| {
        for note in c.damage_notes() {
            eprintln!("{note}");
        }
    })?;
    match (exported, &request.of) {
        (Exported::Code(Some(code)), _) => print!("{code}"),
        (Exported::Team(n), ExportOf::Team { team, dir }) => println!(
            "team-run {team}: {n} controllers in {}",
            gepbot::output::terminal_path(dir)
        ),
        _ => {}
    }
    Ok(())
}
