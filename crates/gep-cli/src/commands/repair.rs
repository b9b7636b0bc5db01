//! `gepbot repair`: a killed run's file rewritten as a finished, indexed MCAP file.

use crate::cli::RepairArgs;
use gepbot::output::terminal_path;

/// Runs the command.
pub fn run(a: RepairArgs) -> anyhow::Result<()> {
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| gep_runfile::repair::repaired_path(&a.file));
    let r = gep_runfile::repair::repair(&a.file, &out, a.force)?;
    let cut: String = (r.cut.iter())
        .map(|(k, c)| format!("; run {k} {c}"))
        .collect();
    println!(
        "{} → {}: {} messages kept{}, {} of {} run(s) finished{cut}",
        terminal_path(&a.file),
        terminal_path(&out),
        r.messages,
        if r.truncated {
            " (the file ended early)"
        } else {
            ""
        },
        r.finished,
        r.runs
    );
    if r.trailing > 0 {
        println!(
            "{}: {} bytes after the end of the finished file (ignored)",
            terminal_path(&a.file),
            r.trailing
        );
    }
    for d in &r.dropped {
        println!("dropped: {d}");
    }
    if r.orphans > 0 {
        println!(
            "dropped: {} message(s) whose channel was declared in a damaged part",
            r.orphans
        );
    }
    Ok(())
}
