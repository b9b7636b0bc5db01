//! What the user typed: the clap definition of every command and flag.

use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};

use gepbot::codegen::Lang;

/// Evolve robot controllers with Gene Expression Programming.
#[derive(Debug, Parser)]
#[command(name = "gepbot", version, about, long_about = None)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// gepbot's commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evolve controllers as a config file says and record the runs in an MCAP file.
    Evolve(EvolveArgs),
    /// Re-simulate a recorded controller and check its fitness.
    Replay(ReplayArgs),
    /// Rewrite what checks out of a killed or damaged run file as a finished, indexed MCAP file (damaged chunks dropped and listed)
    Repair(RepairArgs),
    /// Write a recorded controller as standalone code (Rust, C, Python) for a real robot.
    Export(ExportArgs),
    /// The study's statistics over the runs of an experiment, optionally compared with another.
    Report(ReportArgs),
    /// Test every controller of the final populations in another world.
    Generalize(GeneralizeArgs),
    /// Run the whole study (every experiment of its chapters 3-5, configs/) and write its report.
    Study(StudyArgs),
    /// Check config files without running them.
    Check(CheckArgs),
    /// Score random chromosomes of a config's initial population: how often chance alone
    /// reaches the success predicate.
    Sample(SampleArgs),
    /// List the built-in worlds.
    Worlds(WorldsArgs),
    /// Draw a built-in world.
    Show(ShowArgs),
}

/// Flags of `gepbot evolve`.
#[derive(Debug, Args)]
pub struct EvolveArgs {
    /// The experiment's TOML file (see configs/); with `--resume` alone, the config the file
    /// records.
    #[arg(long, short, required_unless_present = "resume")]
    pub config: Option<PathBuf>,
    /// Number of runs (overrides `runs`).
    #[arg(long)]
    pub runs: Option<usize>,
    /// Base seed (overrides `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Generations (overrides `evolution.generations`).
    #[arg(long)]
    pub generations: Option<usize>,
    /// Population size (overrides `evolution.population`).
    #[arg(long)]
    pub population: Option<usize>,
    /// Head length (overrides `algorithm.head`), e.g. for a head-size sweep.
    #[arg(long)]
    pub head: Option<usize>,
    /// Training world (overrides `world.name`), e.g. to run one config in rooms 1-5.
    #[arg(long)]
    pub world: Option<String>,
    /// Only the runs of shard i of n (`--shard 0/4`): runs k with k mod n = i.
    #[arg(long)]
    pub shard: Option<String>,
    /// Continue the runs of this file (interrupted, or to more generations): alone, it
    /// continues the recorded experiment into the file's target (`x.partial.mcap` → `x.mcap`);
    /// the result equals an uninterrupted run.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Set a config key before running (`--set grid.heading=compass`; repeatable); the
    /// recorded config holds the result.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output file (default `runs/<config stem>.mcap`); written as `<stem>.partial.mcap`
    /// and renamed when complete.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing output file (or discard an earlier partial one).
    #[arg(long)]
    pub force: bool,
    /// No progress bar or per-run lines.
    #[arg(long, short)]
    pub quiet: bool,
    /// Serve the run live to Foxglove (Open connection → Foxglove WebSocket) while it runs:
    /// every run's statistics and best, and the best controller's episode (default address
    /// 127.0.0.1:8765; port 0: any free one).
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, default_missing_value = gepbot::live::DEFAULT_ADDR)]
    pub live: Option<String>,
}

/// Flags of `gepbot replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A run file written by `gepbot evolve`.
    #[arg(required_unless_present = "chromosome")]
    pub file: Option<PathBuf>,
    /// Replay this chromosome (Karva notation, as `replay` prints it) instead of a recorded
    /// one; needs `--config`.
    #[arg(long, requires = "config", conflicts_with = "file")]
    pub chromosome: Option<String>,
    /// The experiment a `--chromosome` belongs to.
    #[arg(long, short)]
    pub config: Option<PathBuf>,
    /// Which run (default 0); in a co-evolved file, role r of team-run k is run k·R + r,
    /// replayed in the team it was scored in.
    #[arg(long, default_value_t = 0)]
    pub run: usize,
    /// Which generation's best (default: the last recorded).
    #[arg(long)]
    pub generation: Option<usize>,
    /// The team a co-evolved team-run ended with (each role's last best), instead of a run.
    #[arg(long, conflicts_with_all = ["run", "generation", "chromosome"])]
    pub team: Option<usize>,
    /// Replay in another world (generalization); the fitness check is then skipped.
    #[arg(long)]
    pub world: Option<String>,
    /// Replay on rapier2d's dynamic bodies (continuous worlds); the fitness is checked only
    /// when the run itself was dynamic.
    #[arg(long)]
    pub dynamic: bool,
    /// Replay under other noise than the run's (beyond the study): `none`, or `[noise]` keys
    /// such as `sensor_relative=0.1,wheel_relative=0.1,trials=5`; the fitness check is then
    /// skipped.
    #[arg(long, value_name = "none|KEY=VALUE,...")]
    pub noise: Option<String>,
    /// Write a picture of the world and the path (SVG).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Write the replay as a Foxglove scene file (MCAP).
    #[arg(long)]
    pub mcap: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print a JSON summary instead of text.
    #[arg(long)]
    pub json: bool,
    /// Then stream the replay live to Foxglove in real time, again and again, until Ctrl-C
    /// (default address 127.0.0.1:8765; port 0: any free one).
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, default_missing_value = gepbot::live::DEFAULT_ADDR)]
    pub live: Option<String>,
    /// With `--live`: play this many times faster (0.5: half speed).
    #[arg(long, default_value_t = 1.0, requires = "live")]
    pub speed: f64,
}

/// Flags of `gepbot export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A run file written by `gepbot evolve`.
    pub file: PathBuf,
    /// Which run (default 0); in a co-evolved file, role r of team-run k is run k·R + r.
    #[arg(long, default_value_t = 0)]
    pub run: usize,
    /// Which generation's best (default: the last recorded).
    #[arg(long)]
    pub generation: Option<usize>,
    /// Every role's controller of the team a co-evolved team-run ended with, one file per
    /// role (`role1.rs`, ...) in the folder `--out`.
    #[arg(long, requires = "out", conflicts_with_all = ["run", "generation", "vectors"])]
    pub team: Option<usize>,
    /// The language of the code.
    #[arg(long, value_parser = lang_parser())]
    pub lang: Lang,
    /// Add a main that reads one input per line on standard input and prints the output(s).
    #[arg(long)]
    pub main: bool,
    /// Write here instead of standard output (with `--team`: the folder of the roles' files).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write test vectors (inputs;outputs per line, computed by gepbot) to this file.
    #[arg(long)]
    pub vectors: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

/// `--lang`: the export languages by name, each with its summary in `--help`.
fn lang_parser() -> impl TypedValueParser<Value = Lang> {
    PossibleValuesParser::new(Lang::ALL.map(|l| PossibleValue::new(l.name()).help(l.summary())))
        .try_map(|name| name.parse::<Lang>())
}

/// Flags of `gepbot repair`.
#[derive(Debug, Args)]
pub struct RepairArgs {
    /// A run file, typically the partial file of a killed run.
    pub file: PathBuf,
    /// The repaired file (default `<stem>.repaired.mcap` beside it, `.partial` dropped).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
}

/// Flags of `gepbot worlds`.
#[derive(Debug, Args)]
pub struct WorldsArgs {
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Flags of `gepbot show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// A built-in world.
    pub world: String,
    /// Write an SVG picture here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Replace an existing picture.
    #[arg(long)]
    pub force: bool,
}

/// Flags of `gepbot sample`.
#[derive(Debug, Args)]
pub struct SampleArgs {
    /// The experiment's TOML file.
    #[arg(long, short)]
    pub config: PathBuf,
    /// Random chromosomes to score.
    #[arg(long, default_value_t = 100_000)]
    pub count: usize,
    /// Seed of the draws (default: the config's seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Head length (overrides `algorithm.head`).
    #[arg(long)]
    pub head: Option<usize>,
    /// World (overrides `world.name`).
    #[arg(long)]
    pub world: Option<String>,
    /// Set a config key (`--set evolution.init=root-function-half`; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Flags of `gepbot check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Config files.
    #[arg(required = true)]
    pub configs: Vec<PathBuf>,
    /// Set a config key before checking (`--set noise.trials=3`; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

/// Flags of `gepbot report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Run files of one experiment (runs are merged by seed).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Run files of a second experiment to compare with (Mann-Whitney U).
    #[arg(long, num_args = 1..)]
    pub compare: Vec<PathBuf>,
    /// Write the charts into this folder (SVG and PNG).
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Write tidy CSV tables into this folder: generations.csv (run × generation), runs.csv
    /// (one row per run), tests.csv (run × test world).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Print Markdown (embedding the charts).
    #[arg(long)]
    pub markdown: bool,
    /// Report only the first N generations of each run (e.g. the 200-generation arm of
    /// 500-generation runs); final-population statistics are then left out.
    #[arg(long)]
    pub generations: Option<usize>,
    /// Treat each file as its own experiment and report against head size (a head sweep).
    #[arg(long, conflicts_with = "compare")]
    pub by_head: bool,
    /// Replace existing charts in `--plots` and tables in `--csv`.
    #[arg(long)]
    pub force: bool,
}

/// Flags of `gepbot generalize`.
#[derive(Debug, Args)]
pub struct GeneralizeArgs {
    /// A run file.
    pub file: PathBuf,
    /// The test world.
    #[arg(long)]
    pub world: String,
    /// Test fitness counted as good (default: 95% of the test world's maximum).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Test on rapier2d's dynamic bodies (continuous worlds).
    #[arg(long)]
    pub dynamic: bool,
    /// Test under other noise than the run's (beyond the study): `none`, or `[noise]` keys
    /// such as `sensor_relative=0.1,trials=5` (drawn from streams of no generation).
    #[arg(long, value_name = "none|KEY=VALUE,...")]
    pub noise: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Flags of `gepbot study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The study folder (runs/, REPORT.md, plots/, csv/); default `study`.
    #[arg(conflicts_with = "out")]
    pub folder: Option<PathBuf>,
    /// The study folder (as the positional argument).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only these experiments (with the run sets their tables need), e.g. `--only wall-grid forage`;
    /// an experiment beyond the study runs only by name or with `--beyond`.
    #[arg(long, num_args = 1..)]
    pub only: Vec<String>,
    /// The experiments beyond the study too (its further work: the reality gap, teams, ...);
    /// by default only the study's own run.
    #[arg(long)]
    pub beyond: bool,
    /// Runs and generations of every experiment times this (runs at least 2), for a quick look.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// The folder of the experiment configs.
    #[arg(long, default_value = "configs")]
    pub configs: PathBuf,
    /// Write `study.sbatch` (a Slurm job array) and `report.sbatch` into the folder instead of running.
    #[arg(long, conflicts_with = "report_only")]
    pub slurm: bool,
    /// Shards per run set in the Slurm array (at most its runs).
    #[arg(long, default_value_t = 4, requires = "slurm")]
    pub shards: usize,
    /// Only write the report from the run files already in the folder.
    #[arg(long)]
    pub report_only: bool,
    /// No progress lines.
    #[arg(long, short)]
    pub quiet: bool,
    /// Serve the run sets in flight live to Foxglove, each under `/<run set>/...` (default
    /// address 127.0.0.1:8765; port 0: any free one).
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, default_missing_value = gepbot::live::DEFAULT_ADDR, conflicts_with_all = ["slurm", "report_only"])]
    pub live: Option<String>,
    /// Also print the study's results (every claim's verdict, every experiment's tables) as
    /// JSON on stdout; with `--report-only`, of the run files already in the folder.
    #[arg(long, conflicts_with = "slurm")]
    pub json: bool,
}
