//! Re-running one controller in its task with everything recorded: the data behind replay,
//! the Foxglove scene of a run's best controller, pictures and summaries.

use gep_core::Phenotype;
use gep_sim::continuous::{self, NoiseKey};
use gep_sim::grid::GridStep;
use gep_sim::network::Controller;
use serde::Serialize;

use crate::experiment::Task;
use gep_runfile::scene;
use gep_runfile::topics::{REPLAY_PREFIX, SceneTopic};
use gep_runfile::{ConfigMessage, RunWriter, Sink, Time, files};
use std::path::Path;

/// Seconds of log time between the last generation record and the best controller's replay.
pub const REPLAY_GAP: f64 = 10.0;

/// One recorded step of the first start.
#[derive(Clone, Debug, Serialize)]
pub struct Frame {
    /// Simulated time (s).
    pub t: f64,
    /// Position (m; grid: cell centre, 1 m per cell, y up).
    pub x: f64,
    /// Position (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
    /// The 8 readings (continuous worlds).
    pub readings: Vec<f32>,
    /// The gene that produced the result.
    pub gene: usize,
    /// The command(s) of the step as terminal indices of the genome's alphabet, one per
    /// output (-1: none; the start pose has none).
    #[serde(skip)]
    pub action: [i32; 2],
}

fn one_trial(trials: &[f64]) -> bool {
    trials.len() <= 1
}

/// A replayed controller.
#[derive(Clone, Debug, Serialize)]
pub struct Replay {
    /// Fitness over all starts.
    pub fitness: f64,
    /// Steps over all starts.
    pub steps: usize,
    /// Collisions over all starts.
    pub collisions: usize,
    /// Steps each gene produced the result, over all starts.
    pub gene_use: Vec<usize>,
    /// Food eaten (foraging).
    pub food: usize,
    /// Fitness of each start (of the first trial, under noise).
    pub per_start: Vec<f64>,
    /// Fitness of each noisy trial (written only when there are several).
    #[serde(skip_serializing_if = "one_trial")]
    pub trials: Vec<f64>,
    /// Frames of the first start (of a team: of its first member).
    #[serde(skip)]
    pub frames: Vec<Frame>,
    /// A team's other members' frames, member 2 first (beyond the study).
    #[serde(skip)]
    pub members: Vec<Vec<Frame>>,
    /// Steps each gene drove, by team member (first trial; one entry for a lone robot).
    #[serde(skip)]
    pub member_gene_use: Vec<Vec<usize>>,
    /// Grid worlds: the first start's cell and steps, for ASCII pictures.
    #[serde(skip)]
    pub grid_path: Option<(usize, Vec<GridStep>)>,
}

/// Runs `p` in `task` from every start under the noise of `key`, recording the first start
/// of the first trial.
pub fn replay(task: &Task, p: &Phenotype, key: NoiseKey) -> Replay {
    replay_members(task, &[p], key)
}

/// As [`replay`], for a heterogeneous team: member i runs `programs[i]` (one program: every
/// member runs it).
pub fn replay_members(task: &Task, programs: &[&Phenotype], key: NoiseKey) -> Replay {
    let controllers: Vec<Controller<'_>> =
        programs.iter().map(|p| Controller::Program(p)).collect();
    replay_controllers(task, &controllers, key)
}

/// As [`replay_members`], for controllers of any kind (a network's: one member, whose
/// every step is gene 0).
pub fn replay_controllers(task: &Task, programs: &[Controller<'_>], key: NoiseKey) -> Replay {
    let p = programs[0];
    match task {
        Task::Grid(t) => {
            let room = t.room();
            let mut steps: Vec<Vec<GridStep>> = vec![Vec::new(); room.starts().len()];
            let outcomes = t.controller_run_observed(p, |i, st| steps[i].push(st));
            let mut gene_use = vec![0; p.genes()];
            for st in steps.iter().flatten() {
                gene_use[st.gene.min(p.genes() - 1)] += 1;
            }
            let start = room.starts()[0];
            let first = std::mem::take(&mut steps[0]);
            let w = room.width();
            let h = room.height() as f64;
            let cell_xy = |c: usize| ((c % w) as f64 - 0.5, h - 1.5 - (c / w) as f64);
            let alphabet = gep_sim::grid::alphabet();
            let command = |st: &GridStep| {
                st.action
                    .and_then(|name| alphabet.terminal(name))
                    .map_or(-1, |t| t.0 as i32)
            };
            let frames = std::iter::once((start.cell, start.heading, 0, -1))
                .chain(
                    first
                        .iter()
                        .map(|st| (st.cell, st.heading, st.gene, command(st))),
                )
                .enumerate()
                .map(|(k, (c, heading, gene, action))| {
                    let (x, y) = cell_xy(c);
                    Frame {
                        t: k as f64 * 0.1,
                        x,
                        y,
                        theta: heading.radians(),
                        readings: vec![],
                        gene,
                        action: [action, -1],
                    }
                })
                .collect();
            Replay {
                fitness: outcomes.iter().map(|o| o.fitness).sum(),
                steps: outcomes.iter().map(|o| o.steps).sum(),
                collisions: outcomes.iter().map(|o| o.collisions).sum(),
                member_gene_use: vec![gene_use.clone()],
                gene_use,
                food: 0,
                per_start: outcomes.iter().map(|o| o.fitness).collect(),
                trials: vec![outcomes.iter().map(|o| o.fitness).sum()],
                frames,
                members: Vec::new(),
                grid_path: Some((start.cell, first)),
            }
        }
        Task::Continuous(t) => {
            let team = if t.is_team() { t.team().size } else { 1 };
            let mut all: Vec<Vec<Frame>> = vec![Vec::new(); team];
            let dt = t.robot().dt as f64;
            // a team's index is its member's; a lone robot's is its start's (only the first shown)
            let mut record = |trial: usize, i: usize, s: &continuous::StepRecord| {
                if trial == 0 && i < team {
                    all[i].push(Frame {
                        t: (s.step + 1) as f64 * dt,
                        x: s.pose.x as f64,
                        y: s.pose.y as f64,
                        theta: s.pose.theta as f64,
                        readings: s.readings.to_vec(),
                        gene: s.gene,
                        action: s.action.map(i32::from),
                    });
                }
            };
            let homogeneous = vec![p; team];
            let members = if programs.len() > 1 {
                programs
            } else {
                &homogeneous[..]
            };
            let trials = t.controller_trials(members, key, &mut record);
            let outcomes = &trials.outcomes[0];
            for (frames, start) in all.iter_mut().zip(&t.world().starts) {
                frames.insert(
                    0,
                    Frame {
                        t: 0.0,
                        x: start.x as f64,
                        y: start.y as f64,
                        theta: start.theta as f64,
                        readings: vec![],
                        gene: 0,
                        action: [-1, -1],
                    },
                );
            }
            let frames = all.remove(0);
            let genes = programs.iter().map(|p| p.genes()).max().unwrap_or(1);
            let mut gene_use = vec![0; genes];
            for o in outcomes {
                for (g, n) in o.gene_use.iter().enumerate() {
                    gene_use[g] += n;
                }
            }
            Replay {
                fitness: trials.fitness,
                steps: outcomes.iter().map(|o| o.steps).sum(),
                collisions: outcomes.iter().map(|o| o.collisions).sum(),
                food: outcomes.iter().map(|o| o.food).sum(),
                gene_use,
                per_start: outcomes.iter().map(|o| o.fitness).collect(),
                trials: trials
                    .outcomes
                    .iter()
                    .map(|o| o.iter().map(|e| e.fitness).sum())
                    .collect(),
                frames,
                members: all,
                member_gene_use: outcomes.iter().map(|o| o.gene_use.clone()).collect(),
                grid_path: None,
            }
        }
    }
}

/// The static arena of a task as (boxes, discs, food).
type Arena = (
    Vec<(f64, f64, f64, f64)>,
    Vec<(f64, f64, f64)>,
    Vec<(f64, f64, f64)>,
);

fn arena(task: &Task) -> Arena {
    match task {
        Task::Grid(t) => {
            let room = t.room();
            let (w, h) = (room.width(), room.height() as f64);
            let boxes = (0..w * room.height())
                .filter(|&c| room.is_wall(c))
                .map(|c| ((c % w) as f64 - 1.0, h - 2.0 - (c / w) as f64, 1.0, 1.0))
                .collect();
            (boxes, vec![], vec![])
        }
        Task::Continuous(t) => {
            let w = t.world();
            let mut boxes = Vec::new();
            let mut discs = Vec::new();
            for s in w.solids() {
                match s {
                    continuous::Shape::Box { x, y, w, h } => {
                        boxes.push((x as f64, y as f64, w as f64, h as f64))
                    }
                    continuous::Shape::Disc { x, y, r } => {
                        discs.push((x as f64, y as f64, r as f64))
                    }
                    continuous::Shape::Segment { x1, y1, x2, y2 } => {
                        let (x, y) = (x1.min(x2) as f64, y1.min(y2) as f64);
                        boxes.push((
                            x,
                            y,
                            ((x2 - x1).abs() as f64).max(0.02),
                            ((y2 - y1).abs() as f64).max(0.02),
                        ));
                    }
                }
            }
            let food = w
                .food
                .iter()
                .map(|f| (f[0] as f64, f[1] as f64, w.food_radius as f64))
                .collect();
            (boxes, discs, food)
        }
    }
}

/// Writes the Foxglove scene of a replay starting at log time `start` (s): the arena (topic
/// `<prefix>/arena`), the robot per frame (`<prefix>/robot`, at most `max_frames`), its
/// transform (`<prefix>/tf`) and its path.
pub fn write_scene(
    w: &mut impl Sink,
    prefix: &str,
    task: &Task,
    r: &Replay,
    max_frames: usize,
    start: f64,
) -> anyhow::Result<()> {
    let (boxes, discs, food) = arena(task);
    w.record(
        &SceneTopic::Arena.of(prefix),
        Time::from_secs(start).nanos(),
        &scene::arena(&boxes, &discs, &food),
    )?;
    let (radius, rim, angles) = match task {
        Task::Grid(_) => (0.35, 0.35, continuous::SENSOR_ANGLES),
        Task::Continuous(t) => (
            t.robot().radius as f64,
            t.robot().radius as f64,
            t.sensors().angles,
        ),
    };
    let every = r.frames.len().div_ceil(max_frames.max(1)).max(1);
    let child = format!("{}robot", prefix.trim_start_matches('/').replace('/', "_"));
    // each reading as a ray (angle, from the rim, length)
    let rays = |f: &Frame| -> Vec<(f64, f64, f64)> {
        let ray = |(&d, a): (&f32, f32)| (a as f64, rim, d as f64);
        f.readings.iter().zip(angles).map(ray).collect()
    };
    // a team's other members: one entity each (robot2, robot3, ...) and a path each
    for (m, frames) in r.members.iter().enumerate() {
        let id = format!("robot{}", m + 2);
        for f in frames.iter().step_by(every) {
            let t = Time::from_secs(start + f.t);
            let robot = scene::robot(t, &id, (f.x, f.y, f.theta), radius, &rays(f));
            w.record(&SceneTopic::Robot.of(prefix), t.nanos(), &robot)?;
        }
        let end = Time::from_secs(start + frames.last().map_or(0.0, |f| f.t));
        let points: Vec<(f64, f64)> = frames.iter().map(|f| (f.x, f.y)).collect();
        w.record(
            &SceneTopic::Path.of(prefix),
            end.nanos(),
            &scene::path(end, &format!("path{}", m + 2), &points),
        )?;
    }
    for f in r.frames.iter().step_by(every) {
        let t = Time::from_secs(start + f.t);
        let robot = scene::robot(t, "robot", (f.x, f.y, f.theta), radius, &rays(f));
        w.record(&SceneTopic::Robot.of(prefix), t.nanos(), &robot)?;
        w.record(
            &SceneTopic::Transform.of(prefix),
            t.nanos(),
            &scene::transform(t, &child, f.x, f.y, f.theta),
        )?;
    }
    let end = Time::from_secs(start + r.frames.last().map_or(0.0, |f| f.t));
    let points: Vec<(f64, f64)> = r.frames.iter().map(|f| (f.x, f.y)).collect();
    w.record(
        &SceneTopic::Path.of(prefix),
        end.nanos(),
        &scene::path(end, "path", &points),
    )?;
    w.flush()
}

/// The replay drawn over its world as SVG: the grid cells visited, or the continuous path.
pub fn picture(task: &Task, r: &Replay) -> String {
    match task {
        Task::Grid(t) => {
            let cells: Vec<usize> = r
                .grid_path
                .iter()
                .flat_map(|(s, p)| std::iter::once(*s).chain(p.iter().map(|st| st.cell)))
                .collect();
            gep_sim::grid::render_room_svg(t.room(), &cells)
        }
        Task::Continuous(t) => {
            let path: Vec<_> = r
                .frames
                .iter()
                .map(|f| gep_sim::continuous::Pose {
                    x: f.x as f32,
                    y: f.y as f32,
                    theta: f.theta as f32,
                })
                .collect();
            // the starts this task runs from (a lone robot's, or its team's), not every start
            // the world has
            let mut world = t.world().clone();
            let used = if t.is_team() {
                t.team().size
            } else {
                t.starts().len()
            };
            world.starts.truncate(used);
            gep_sim::continuous::render_svg(&world, &path, t.robot().radius)
        }
    }
}

/// Writes the replay's Foxglove scene (topics under `/replay`) as a run file of its own with
/// `header` as its config message, claimed by this process, written beside `out` and renamed
/// into place when complete (`out` was checked with `force` before).
pub fn write_replay_file(
    out: &Path,
    header: &ConfigMessage,
    task: &Task,
    r: &Replay,
    force: bool,
) -> anyhow::Result<()> {
    let mut w = RunWriter::create_new(files::NewFile::create(out, force)?, header)?;
    write_scene(&mut w, REPLAY_PREFIX, task, r, usize::MAX, 0.0)?;
    w.finish(0, false)
}
