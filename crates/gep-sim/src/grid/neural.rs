//! Networks in grid rooms: a network reads the 8 wall sensors (F, FR, R, BR, B, BL, L, FL;
//! 1 for a wall) and chooses one of the 4 moves (MF, MB, MR, ML), the largest output; a
//! network is a pure function of the sensor mask, so it becomes a move table.

use super::controller::GridController;
use super::task::{GridStep, StartOutcome, WallFollowing};
use crate::network::{Controller, Network};

/// The inputs a grid network reads: the 8 wall sensors.
pub const NETWORK_INPUTS: usize = 8;

/// The outputs a grid network computes: one per move.
pub const NETWORK_OUTPUTS: usize = 4;

/// A network's input for sensor mask `mask`: bit i as 0 or 1.
pub fn network_input(mask: u8) -> [f64; NETWORK_INPUTS] {
    std::array::from_fn(|i| f64::from((mask >> i) & 1))
}

/// A network's move for every sensor mask (a [`super::Move`] as its index): all of what it
/// does in a grid room, so two networks of one table score the same.
pub fn network_moves(net: &Network) -> [u8; 256] {
    let mut hidden = vec![0.0; net.hidden()];
    let mut out = vec![0.0; net.outputs()];
    std::array::from_fn(|m| net.choose(&network_input(m as u8), &mut hidden, &mut out) as u8)
}

/// A network as a grid controller: its move for every mask.
pub fn network_controller(net: &Network) -> GridController<'static> {
    let moves = network_moves(net);
    GridController::of_moves(|m| moves[m as usize])
}

impl WallFollowing {
    /// Runs every start with `controller`, reporting each step with its start's index, as
    /// [`WallFollowing::run_observed`] runs a program.
    pub fn controller_run_observed(
        &self,
        controller: Controller<'_>,
        observe: impl FnMut(usize, GridStep),
    ) -> Vec<StartOutcome> {
        match controller {
            Controller::Program(p) => self.run_observed(p, observe),
            Controller::Network(net) => self.run_controlled(network_controller(net), observe),
        }
    }

    /// The fitness of eq. 4.1 of a network.
    pub fn network_fitness(&self, net: &Network) -> f64 {
        self.moves_fitness(&network_moves(net))
    }

    /// The fitness of eq. 4.1 of the controller that makes move `moves[mask]` on each sensor
    /// mask (a network's [`network_moves`]).
    pub fn moves_fitness(&self, moves: &[u8; 256]) -> f64 {
        let controller = GridController::of_moves(|m| moves[m as usize]);
        let outcomes = self.run_controlled(controller, |_, _| {});
        outcomes.iter().map(|o| o.fitness).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Move, Room};

    #[test]
    fn a_network_that_always_moves_forward_scores_as_its_table() {
        let task = WallFollowing::new(Room::builtin("room2").unwrap());
        let nh = 2;
        let mut w = vec![0.0; crate::network::weight_count(NETWORK_INPUTS, nh, NETWORK_OUTPUTS)];
        // MR's bias wins everywhere
        w[nh * (NETWORK_INPUTS + 1) + 2 * (nh + 1)] = 1.0;
        let net = Network::new(NETWORK_INPUTS, nh, NETWORK_OUTPUTS, w).unwrap();
        let mut c = network_controller(&net);
        for m in [0u8, 1, 255] {
            assert_eq!(c.decide(m), (Some(Move::Right), 0));
        }
        let mut steps = 0;
        let outcomes = task.controller_run_observed(Controller::Network(&net), |_, s| {
            assert_eq!(s.action, Some("MR"));
            steps += 1;
        });
        assert!(steps > 0);
        let sum: f64 = outcomes.iter().map(|o| o.fitness).sum();
        assert_eq!(sum, task.network_fitness(&net));
    }
}
