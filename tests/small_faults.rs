//! The smaller faults of issue 37, each reproduced through the binary: a `%` in a `--slurm`
//! folder, a flood of live connections, bidi controls in `--json`, a missing config section,
//! internal type names in config errors, and a sample table that moved after the run.

mod common;
use common::*;

/// A `%` in the study folder reaches `#SBATCH --output` as `%%`, so Slurm's `%j`/`%A`
/// patterns do not rewrite the folder the logs go to; the shell lines keep it as it is.
#[test]
fn a_percent_in_a_slurm_folder_is_escaped_in_the_sbatch_lines() {
    let dir = scratch("slurm-percent").join("100%j of %A");
    let o = gepbot(&[
        "study",
        dir.to_str().unwrap(),
        "--scale",
        "0.02",
        "--only",
        "wall-grid",
        "--slurm",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let dir = std::fs::canonicalize(&dir).unwrap();
    let shown = dir.to_str().unwrap();
    let pattern = shown.replace('%', "%%");
    let array = std::fs::read_to_string(dir.join("study.sbatch")).unwrap();
    assert!(
        array.contains(&format!(
            "\n#SBATCH --output=\"{pattern}\"/slurm/task-%A_%a.log\n"
        )),
        "{array}"
    );
    assert!(array.contains(&format!("\nD='{shown}'\n")), "{array}");
    let report = std::fs::read_to_string(dir.join("report.sbatch")).unwrap();
    assert!(
        report.contains(&format!(
            "\n#SBATCH --output=\"{pattern}\"/slurm/report-%j.log\n"
        )),
        "{report}"
    );
}
