//! Wall following on the grid (eq. 4.1): new wall-adjacent cells earn points, collisions and
//! steps away from the walls cost, a start without a move in its first steps is penalised
//! and stopped.

use gep_core::{EvalContext, Phenotype, Problem};
use serde::{Deserialize, Serialize};

use super::controller::{GridController, RegulatorReading};
use super::heading::{BackMove, Heading, HeadingModel};
use super::room::{Room, Start};
use super::semantics::{GridPrimitives, Move};

/// What a step whose program returns no action does (`[grid] no_action`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoAction {
    /// The robot stays where it is (no move, no collision).
    #[default]
    Stay,
    /// The robot moves forward, as if the program had returned MF.
    Forward,
}

/// What the idle rule stops (`[grid] idle_stops`): "a high penalty ... and the program
/// terminated".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IdleStops {
    /// The idle start ends with the penalty; the other starts still run.
    #[default]
    Start,
    /// The whole evaluation ends with the penalty: later starts are not run (they score 0).
    Evaluation,
}

/// Parameters of the grid wall-following fitness; defaults are the study's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridParams {
    /// Steps from each start. Default 100.
    pub steps: usize,
    /// Added per collision with a wall (the robot stays). Default −5.
    pub collision: f64,
    /// Added per step that ends on a cell not next to a wall. Default −10.
    pub off_wall: f64,
    /// A start that has not moved after this many steps is stopped. Default 10.
    pub idle_steps: usize,
    /// Added when a start is stopped for not moving. Default −100.
    pub idle_penalty: f64,
    /// The robot's heading: `relative` (default; the study's robot) or `compass`
    /// (Lazarus & Hu's fixed north).
    pub heading: HeadingModel,
    /// Relative heading: whether MB turns the robot to face back (`turn`, default) or keeps
    /// its heading (`keep`).
    pub back: BackMove,
    /// A step whose program returns no action: `stay` (default) or `forward`.
    pub no_action: NoAction,
    /// The idle rule ends the `start` (default) or the whole `evaluation`.
    pub idle_stops: IdleStops,
    /// mgGEP-RG's routing: `action` (default) or `truth` (written only when not the default,
    /// so that configs of every other reading record the bytes they always did).
    #[serde(skip_serializing_if = "RegulatorReading::is_default")]
    pub regulator: RegulatorReading,
}

impl Default for GridParams {
    fn default() -> Self {
        GridParams {
            steps: 100,
            collision: -5.0,
            off_wall: -10.0,
            idle_steps: 10,
            idle_penalty: -100.0,
            heading: HeadingModel::default(),
            back: BackMove::default(),
            no_action: NoAction::default(),
            idle_stops: IdleStops::default(),
            regulator: RegulatorReading::default(),
        }
    }
}

/// One step of a recorded grid run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridStep {
    /// The cell after the step.
    pub cell: usize,
    /// The heading after the step.
    pub heading: Heading,
    /// The move the program chose (`None`: no action).
    pub action: Option<&'static str>,
    /// The gene that produced the result.
    pub gene: usize,
    /// Whether the move hit a wall.
    pub collision: bool,
}

/// What one start earned.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StartOutcome {
    /// The start's fitness.
    pub fitness: f64,
    /// Wall-adjacent cells visited (the start cell included).
    pub cells: usize,
    /// Collisions.
    pub collisions: usize,
    /// Steps run.
    pub steps: usize,
    /// Whether the start was stopped for not moving.
    pub idle: bool,
    /// Whether the start was not run because an earlier one ended the evaluation.
    pub skipped: bool,
}

/// A start's walk so far: where the robot is, facing where, what it earned, whether it moved.
#[derive(Clone, Debug)]
pub(super) struct Walk {
    pub(super) cell: usize,
    pub(super) heading: Heading,
    pub(super) out: StartOutcome,
    pub(super) moved: bool,
}

/// The wall-following task in one room, from each of its start cells.
#[derive(Clone, Debug)]
pub struct WallFollowing {
    room: Room,
    params: GridParams,
    pub(super) masks: Vec<u8>,
}

impl WallFollowing {
    /// The task in `room` with the study's parameters.
    pub fn new(room: Room) -> Self {
        Self::with_params(room, GridParams::default())
    }

    /// The task with explicit parameters.
    pub fn with_params(room: Room, params: GridParams) -> Self {
        let mut masks: Vec<u8> = (0..room.width() * room.height())
            .filter(|&c| !room.is_wall(c))
            .flat_map(|c| Heading::ALL.map(|h| params.heading.mask(room.sensor_mask(c), h)))
            .collect();
        masks.sort_unstable();
        masks.dedup();
        WallFollowing {
            room,
            params,
            masks,
        }
    }

    /// The room.
    pub fn room(&self) -> &Room {
        &self.room
    }

    /// The parameters.
    pub fn params(&self) -> &GridParams {
        &self.params
    }

    /// The success predicate: 10 × the room's wall-adjacent cells (every start visits all).
    pub fn success_fitness(&self) -> f64 {
        (self.room.starts().len() * self.room.wall_adjacent_count()) as f64
    }

    /// Runs one start, reporting each step to `observe`.
    pub fn run_start(
        &self,
        controller: &mut GridController<'_>,
        start: Start,
        visited: &mut Vec<bool>,
        mut observe: impl FnMut(GridStep),
    ) -> StartOutcome {
        let mut walk = self.begin(start, visited);
        for step in 0..self.params.steps {
            if self.idles(&mut walk, step) {
                break;
            }
            let (action, gene) = controller.decide(self.mask(&walk));
            observe(self.advance(&mut walk, visited, action, gene));
        }
        walk.out
    }

    /// A start's walk before its first step (`visited` cleared, the start cell scored).
    #[inline(always)]
    pub(super) fn begin(&self, start: Start, visited: &mut Vec<bool>) -> Walk {
        let room = &self.room;
        visited.clear();
        visited.resize(room.width() * room.height(), false);
        let mut out = StartOutcome::default();
        if room.is_wall_adjacent(start.cell) {
            visited[start.cell] = true;
            out.cells = 1;
            out.fitness += 1.0;
        }
        Walk {
            cell: start.cell,
            heading: start.heading,
            out,
            moved: false,
        }
    }

    /// Whether the idle rule stops the walk before `step` (its penalty then added).
    #[inline(always)]
    pub(super) fn idles(&self, walk: &mut Walk, step: usize) -> bool {
        let idle = step == self.params.idle_steps && !walk.moved;
        if idle {
            walk.out.fitness += self.params.idle_penalty;
            walk.out.idle = true;
        }
        idle
    }

    /// The sensor mask the controller reads at the walk's cell and heading.
    #[inline(always)]
    pub(super) fn mask(&self, walk: &Walk) -> u8 {
        (self.params.heading).mask(self.room.sensor_mask(walk.cell), walk.heading)
    }

    /// One step of the walk: the program's `action` (chosen by `gene`) carried out and
    /// scored.
    #[inline(always)]
    pub(super) fn advance(
        &self,
        walk: &mut Walk,
        visited: &mut [bool],
        action: Option<Move>,
        gene: usize,
    ) -> GridStep {
        let (room, p) = (&self.room, &self.params);
        let Walk {
            cell, heading, out, ..
        } = walk;
        let taken = match (action, p.no_action) {
            (None, NoAction::Forward) => Some(Move::Forward),
            (a, _) => a,
        };
        let mut collision = false;
        if let Some(m) = taken {
            let (dir, after) = p.heading.apply(m, *heading, p.back);
            let (dx, dy) = dir.offset();
            match room.neighbour(*cell, dx, dy) {
                Some(next) if !room.is_wall(next) => {
                    (*cell, *heading) = (next, after);
                    walk.moved = true;
                    if room.is_wall_adjacent(*cell) && !visited[*cell] {
                        visited[*cell] = true;
                        out.cells += 1;
                        out.fitness += 1.0;
                    }
                }
                _ => {
                    collision = true;
                    out.collisions += 1;
                    out.fitness += p.collision;
                }
            }
        }
        if !room.is_wall_adjacent(*cell) {
            out.fitness += p.off_wall;
        }
        out.steps += 1;
        GridStep {
            cell: *cell,
            heading: *heading,
            action: action.map(Move::name),
            gene,
            collision,
        }
    }

    /// Runs every start in order, reporting each step with its start's index; an idle start
    /// under `idle_stops = "evaluation"` ends the evaluation (later starts are skipped).
    pub fn run_observed(
        &self,
        phenotype: &Phenotype,
        observe: impl FnMut(usize, GridStep),
    ) -> Vec<StartOutcome> {
        self.run_controlled(GridController::new(phenotype), observe)
    }

    /// Runs every start with `controller`, as [`run_observed`](Self::run_observed) does.
    pub(super) fn run_controlled(
        &self,
        mut controller: GridController<'_>,
        mut observe: impl FnMut(usize, GridStep),
    ) -> Vec<StartOutcome> {
        let mut visited = Vec::new();
        let mut stopped = false;
        let mut outcomes = Vec::with_capacity(self.room.starts().len());
        for (i, &s) in self.room.starts().iter().enumerate() {
            if stopped {
                outcomes.push(StartOutcome {
                    skipped: true,
                    ..StartOutcome::default()
                });
                continue;
            }
            let o = self.run_start(&mut controller, s, &mut visited, |st| observe(i, st));
            stopped = o.idle && self.params.idle_stops == IdleStops::Evaluation;
            outcomes.push(o);
        }
        outcomes
    }

    /// Runs every start; returns each start's outcome.
    pub fn run_all(&self, phenotype: &Phenotype) -> Vec<StartOutcome> {
        self.run_observed(phenotype, |_, _| {})
    }

    /// The fitness of eq. 4.1: the sum over starts.
    pub fn fitness(&self, phenotype: &Phenotype) -> f64 {
        self.run_all(phenotype).iter().map(|o| o.fitness).sum()
    }
}

impl WallFollowing {
    /// A key of the program's behaviour in this room: its move for every sensor mask the room
    /// can show (any free cell, any heading). Programs with the same key take the same moves
    /// everywhere, so they have the same fitness.
    pub fn moves_key(&self, phenotype: &Phenotype) -> Vec<u64> {
        let mut scratch = Vec::new();
        let n = self.masks.len();
        let values = phenotype.eval_columns(&GridPrimitives, &self.masks, n, &mut scratch);
        pack_moves(values.iter().map(|v| v.action()))
    }

    /// The fitness of the program whose [`moves_key`](Self::moves_key) is `key`: the moves
    /// are read from the key, so the program is not run again.
    pub fn fitness_by_moves(&self, phenotype: &Phenotype, key: &[u64]) -> f64 {
        let mut controller = GridController::new(phenotype);
        if key.len() == self.masks.len().div_ceil(MOVES_PER_WORD) {
            for (i, &m) in self.masks.iter().enumerate() {
                controller.know(m, move_code(key, i));
            }
        }
        let outcomes = self.run_controlled(controller, |_, _| {});
        outcomes.iter().map(|o| o.fitness).sum()
    }
}

/// Move codes (3 bits: a [`Move`]'s index, 4 for no action) in one word of a moves key.
const MOVES_PER_WORD: usize = 21;

/// The moves key of a program's moves, one per mask in the task's mask order.
fn pack_moves(moves: impl ExactSizeIterator<Item = Option<Move>>) -> Vec<u64> {
    let mut key = vec![0u64; moves.len().div_ceil(MOVES_PER_WORD)];
    for (i, m) in moves.enumerate() {
        let code = m.map_or(4, |m| m as u64);
        key[i / MOVES_PER_WORD] |= code << (3 * (i % MOVES_PER_WORD));
    }
    key
}

/// The code of move `i` in a moves key (see [`pack_moves`]).
fn move_code(key: &[u64], i: usize) -> u8 {
    (key[i / MOVES_PER_WORD] >> (3 * (i % MOVES_PER_WORD))) as u8 & 7
}

impl Problem for WallFollowing {
    fn evaluate(&self, phenotype: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        self.fitness(phenotype)
    }

    fn behaviour_key(&self, phenotype: &Phenotype) -> Option<Vec<u64>> {
        Some(self.moves_key(phenotype))
    }

    fn evaluate_behaviour(&self, p: &Phenotype, key: &[u64], _: &mut EvalContext) -> f64 {
        self.fitness_by_moves(p, key)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Algorithm;
    use crate::grid::genome;
    use gep_core::{Chromosome, LinkerPrograms, Prng};
    use rand::SeedableRng;

    /// The moves key computed mask by mask with the controller (the program run once per mask).
    fn key_by_controller(task: &WallFollowing, p: &Phenotype) -> Vec<u64> {
        let mut controller = GridController::new(p);
        pack_moves(task.masks.iter().map(|&m| controller.decide(m).0))
    }

    #[test]
    fn the_key_over_all_masks_at_once_is_the_key_mask_by_mask() {
        let algorithms = [
            (Algorithm::Unigenic, 1),
            (
                Algorithm::Multigenic {
                    linker: "IF".into(),
                },
                2,
            ),
            (
                Algorithm::LinkerEvolution {
                    set: vec!["IF".into(), "AND".into(), "OR".into()],
                },
                2,
            ),
            (Algorithm::Regulated, 3),
        ];
        let mut rng = Prng::seed_from_u64(8);
        for room in ["room1", "room3", "room5"] {
            let task = WallFollowing::new(Room::builtin(room).unwrap());
            for (algorithm, genes) in &algorithms {
                let genome = genome(algorithm, 8, *genes).unwrap();
                let linkers = LinkerPrograms::new(&genome);
                for _ in 0..200 {
                    let c = Chromosome::random(&genome, &mut rng);
                    let p = Phenotype::express(&genome, &linkers, &c);
                    assert_eq!(
                        task.moves_key(&p),
                        key_by_controller(&task, &p),
                        "{algorithm:?}"
                    );
                }
            }
        }
    }
}
