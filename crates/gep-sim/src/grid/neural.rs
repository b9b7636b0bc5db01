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
        self.network_key_fitness(&self.network_key(net))
    }

    /// A key of a network's behaviour in this room: its move on each mask the room can show
    /// (any free cell, any heading), as a program's [`moves_key`](Self::moves_key) is;
    /// networks of one key take the same moves everywhere, so they score the same.
    pub fn network_key(&self, net: &Network) -> Vec<u8> {
        let mut hidden = vec![0.0; net.hidden()];
        let mut out = vec![0.0; net.outputs()];
        (self.masks.iter())
            .map(|&m| net.choose(&network_input(m), &mut hidden, &mut out) as u8)
            .collect()
    }

    /// The fitness of eq. 4.1 of the network whose [`network_key`](Self::network_key) is
    /// `key`: its moves read from the key, so the network is not run again.
    pub fn network_key_fitness(&self, key: &[u8]) -> f64 {
        let mut moves = [0u8; 256];
        for (&m, &code) in self.masks.iter().zip(key) {
            moves[m as usize] = code;
        }
        let controller = GridController::of_moves(|m| moves[m as usize]);
        let outcomes = self.run_controlled(controller, |_, _| {});
        outcomes.iter().map(|o| o.fitness).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Move, Room};

    /// A network scores from its key (its moves on the masks the room shows) what it scores
    /// with its whole move table: the room shows no other mask.
    #[test]
    fn a_networks_key_is_all_of_its_behaviour() {
        let mut seed = 1u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for room in ["room1", "room2", "room3", "room4", "room5"] {
            let task = WallFollowing::new(Room::builtin(room).unwrap());
            for _ in 0..20 {
                let n = crate::network::weight_count(NETWORK_INPUTS, 5, NETWORK_OUTPUTS);
                let w: Vec<f64> = (0..n).map(|_| 2.0 * next()).collect();
                let net = Network::new(NETWORK_INPUTS, 5, NETWORK_OUTPUTS, w).unwrap();
                let whole = task.run_controlled(network_controller(&net), |_, _| {});
                let whole: f64 = whole.iter().map(|o| o.fitness).sum();
                let key = task.network_key(&net);
                assert!(key.len() < 256, "{room}: {} masks", key.len());
                assert_eq!(task.network_key_fitness(&key), whole, "{room}");
                assert_eq!(task.network_fitness(&net), whole, "{room}");
            }
        }
    }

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
