//! A start's walk on the grid a step at a time, for a caller's own loop (Gymnasium): the
//! same steps as [`WallFollowing::run_start`], one call each.

use super::heading::Heading;
use super::semantics::Move;
use super::task::{GridStep, StartOutcome, Walk, WallFollowing};
use crate::error::SimError;

/// One start's walk, stepped one move at a time.
pub struct GridEpisode<'t> {
    task: &'t WallFollowing,
    walk: Walk,
    visited: Vec<bool>,
    step: usize,
    done: bool,
    last: Option<GridStep>,
}

impl WallFollowing {
    /// The walk from the room's start `start`, before its first step.
    pub fn stepwise(&self, start: usize) -> Result<GridEpisode<'_>, SimError> {
        let starts = self.room().starts();
        let Some(&s) = starts.get(start) else {
            return Err(SimError::Setting {
                key: "start",
                reason: format!(
                    "start {start} is not in room {}, whose starts are 0..{}",
                    self.room().name(),
                    starts.len()
                ),
            });
        };
        let mut visited = Vec::new();
        let walk = self.begin(s, &mut visited);
        let mut e = GridEpisode {
            task: self,
            walk,
            visited,
            step: 0,
            done: false,
            last: None,
        };
        e.check_end();
        Ok(e)
    }
}

impl GridEpisode<'_> {
    /// Ends the walk when its steps are run or the idle rule stops it.
    fn check_end(&mut self) {
        self.done =
            self.step >= self.task.params().steps || self.task.idles(&mut self.walk, self.step);
    }

    /// The sensor mask the next move is chosen on (bit i: sensor i sees a wall).
    pub fn mask(&self) -> u8 {
        self.task.mask(&self.walk)
    }

    /// The robot's cell.
    pub fn cell(&self) -> usize {
        self.walk.cell
    }

    /// The robot's heading.
    pub fn heading(&self) -> Heading {
        self.walk.heading
    }

    /// What the walk earned so far; once ended, the start's outcome.
    pub fn outcome(&self) -> &StartOutcome {
        &self.walk.out
    }

    /// Whether the walk has ended.
    pub fn done(&self) -> bool {
        self.done
    }

    /// Steps carried out.
    pub fn steps(&self) -> usize {
        self.step
    }

    /// Which cells were visited.
    pub fn visited(&self) -> &[bool] {
        &self.visited
    }

    /// The last step carried out.
    pub fn last(&self) -> Option<&GridStep> {
        self.last.as_ref()
    }

    /// Carries out `action` (`None`: the program returned no action); false (nothing done)
    /// once the walk has ended.
    pub fn step(&mut self, action: Option<Move>) -> bool {
        if self.done {
            return false;
        }
        let s = self
            .task
            .advance(&mut self.walk, &mut self.visited, action, 0);
        self.last = Some(s);
        self.step += 1;
        self.check_end();
        true
    }
}
