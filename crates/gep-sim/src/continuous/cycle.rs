//! Exact cycles of an episode. A controller that reads only its sensors, in a world that does
//! not change, has a future decided by the robot's pose and velocities alone: when that state
//! comes back bit for bit, the steps since repeat for ever. Brent's cycle detection finds it
//! with one saved state compared once a step.

use super::robot::RobotState;

/// The bits of everything an episode's next steps depend on: pose, velocities, wheel speeds
/// and battery.
pub(crate) fn state_bits(s: &RobotState) -> [u32; 8] {
    [
        s.pose.x,
        s.pose.y,
        s.pose.theta,
        s.v,
        s.omega,
        s.left,
        s.right,
        s.battery,
    ]
    .map(f32::to_bits)
}

/// A cycle found: the steps since the saved state, repeating.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cycle {
    /// The robot moves in the cycle; the longest run of steps without moving in the
    /// repeating sequence (across the cycle's end into its start) is `longest_still`.
    Moving {
        /// Steps.
        longest_still: usize,
    },
    /// The robot never moves again.
    Still,
}

/// Watches an episode's states for an exact cycle (Brent: the saved state is replaced by the
/// current one after 1, 2, 4, ... steps, so that a cycle of period P after a lead-in of μ
/// steps is found within about 2·max(μ, P) + P steps; one comparison a step).
#[derive(Clone, Debug, Default)]
pub(crate) struct CycleWatch {
    /// The saved state (`armed` once there is one).
    saved: [u32; 8],
    armed: bool,
    window: usize,
    since: usize,
    /// Steps without moving before the first move since the save (`None`: no move yet).
    lead: Option<usize>,
    /// Longest run without moving between two moves since the save.
    longest: usize,
    /// Steps without moving since the last move (or the save).
    run: usize,
}

impl CycleWatch {
    /// Compares the state at the top of a step with the saved one: the cycle, if they are the
    /// same bits.
    #[inline(always)]
    pub(crate) fn check(&mut self, state: &RobotState) -> Option<Cycle> {
        // x first: it differs at almost every step, and the whole state is built only then
        if state.pose.x.to_bits() == self.saved[0] && self.armed && state_bits(state) == self.saved
        {
            return Some(match self.lead {
                None => Cycle::Still,
                Some(lead) => Cycle::Moving {
                    longest_still: self.longest.max(lead + self.run),
                },
            });
        }
        if self.since == self.window {
            self.saved = state_bits(state);
            self.armed = true;
            self.window = (2 * self.window).max(1);
            self.since = 0;
            self.lead = None;
            self.longest = 0;
            self.run = 0;
        }
        None
    }

    /// Records that a step was taken, and whether the robot moved in it.
    #[inline]
    pub(crate) fn stepped(&mut self, moved: bool) {
        self.since += 1;
        if !moved {
            self.run += 1;
            return;
        }
        match self.lead {
            None => self.lead = Some(self.run),
            Some(_) => self.longest = self.longest.max(self.run),
        }
        self.run = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds `states` (a state and whether the step from it moves) to a watch: the step at
    /// which it reports a cycle, and the cycle.
    fn watch(states: impl Iterator<Item = (u32, bool)>) -> Option<(usize, Cycle)> {
        let mut w = CycleWatch::default();
        for (step, (s, moved)) in states.enumerate() {
            let mut state = RobotState::default();
            state.pose.x = f32::from_bits(s);
            if let Some(c) = w.check(&state) {
                return Some((step, c));
            }
            w.stepped(moved);
        }
        None
    }

    #[test]
    fn a_cycle_is_found_with_its_longest_still_run() {
        // lead-in 0..10, then the cycle 10, 11, 12, 13, 14 (moving only out of 12)
        let seq = (0..10u32)
            .map(|s| (s, true))
            .chain((0..).flat_map(|_| (10..15).map(|s| (s, s == 12))));
        let (step, cycle) = watch(seq.take(200)).unwrap();
        assert!((15..10 + 2 * 10 + 2 * 5).contains(&step), "{step}");
        // the still run 13, 14, 10, 11 goes across the cycle's end
        assert_eq!(cycle, Cycle::Moving { longest_still: 4 });
    }

    #[test]
    fn a_robot_that_stops_moving_is_a_still_cycle_and_distinct_states_are_none() {
        let seq = (0..5u32)
            .map(|s| (s, true))
            .chain((0..).map(|k| (5 + k % 3, false)));
        assert_eq!(watch(seq.take(100)).map(|c| c.1), Some(Cycle::Still));
        assert_eq!(watch((0..1000u32).map(|s| (s, true))), None);
    }
}
