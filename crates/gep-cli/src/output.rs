//! Progress and summaries for the terminal, so commands never format text themselves.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::record::SummaryMessage;

/// A progress bar over runs × generations (hidden when quiet).
pub fn progress(total: u64, quiet: bool) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if quiet {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    let style = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} generations  {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb
}

/// One line per finished run.
pub fn run_line(s: &SummaryMessage, success: f64) -> String {
    let solved = match s.first_success {
        Some(g) => format!(
            "success at generation {g} ({} evaluations)",
            s.evaluations_to_success.unwrap_or(0)
        ),
        None => format!("no success (predicate {success})"),
    };
    let tests: Vec<String> = s.tests.iter().map(|(w, f)| format!("{w} {f}")).collect();
    let tests = if tests.is_empty() {
        String::new()
    } else {
        format!("; test worlds: {}", tests.join(", "))
    };
    format!(
        "run {:>3} seed {:>20}: best {:>9.2} after {} generations, {} evaluations ({} computed); {solved}{tests}{}",
        s.run,
        s.seed,
        s.best,
        s.generations,
        s.evaluations,
        s.computed,
        if s.interrupted { " [interrupted]" } else { "" }
    )
}
