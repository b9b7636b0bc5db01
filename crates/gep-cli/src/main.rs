//! `gepbot`: the command-line tool over gep-core, gep-sim and gep-runfile (the map of the
//! code: docs/ARCHITECTURE.md). Parses, dispatches and maps errors to exit codes (0 success,
//! 2 error, 128 + the signal when a signal stopped a run); nothing else.

use std::process::ExitCode;

use clap::Parser;

use gepbot::output;

mod cli;
mod commands;

/// mimalloc: the engine allocates small vectors (genes, programs, keys) at a high rate.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    // output piped into `head` ends quietly, as other Unix tools do, instead of panicking
    #[cfg(unix)]
    // SAFETY: restoring the default action of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // a file-size limit (`ulimit -f`) makes a write fail with an error naming its file,
    // instead of killing the process with its temporary and lock files left behind
    #[cfg(unix)]
    // SAFETY: setting the action of SIGXFSZ before any thread starts.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Evolve(a) => commands::evolve::run(a),
        cli::Command::Export(a) => commands::export::run(a).map(|()| commands::Outcome::Done),
        cli::Command::Repair(a) => commands::repair::run(a).map(|()| commands::Outcome::Done),
        cli::Command::Replay(a) => commands::replay::run(a).map(|()| commands::Outcome::Done),
        cli::Command::Report(a) => commands::report::run(a).map(|()| commands::Outcome::Done),
        cli::Command::Generalize(a) => {
            commands::generalize::run(a).map(|()| commands::Outcome::Done)
        }
        cli::Command::Study(a) => commands::study::run(a),
        cli::Command::Check(a) => commands::check::run(a).map(|()| commands::Outcome::Done),
        cli::Command::Sample(a) => commands::sample::run(a).map(|()| commands::Outcome::Done),
        cli::Command::Worlds(a) => commands::worlds::list(a).map(|()| commands::Outcome::Done),
        cli::Command::Show(a) => commands::worlds::show(a).map(|()| commands::Outcome::Done),
    };
    match result {
        Ok(commands::Outcome::Done) => ExitCode::SUCCESS,
        Ok(commands::Outcome::Interrupted(code)) => ExitCode::from(code),
        Err(e) => {
            // one line, with no control character of a path or a file's text left raw
            let text = format!("{e:#}").replace('\n', " ");
            eprintln!("gepbot: error: {}", output::terminal(&text));
            ExitCode::from(2)
        }
    }
}
