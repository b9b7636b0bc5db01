//! The grid robot's heading and how a move changes its cell and heading: the study's robot
//! with a heading (sensors read relative to it, side moves turn it) or Lazarus & Hu's fixed
//! compass.

use serde::{Deserialize, Serialize};

use super::semantics::Move;

/// A compass heading on the grid (y grows south).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Heading {
    /// Facing north (`^`).
    North = 0,
    /// Facing east (`>`).
    East = 1,
    /// Facing south (`v`).
    South = 2,
    /// Facing west (`<`).
    West = 3,
}

impl Heading {
    /// All headings, clockwise from north.
    pub const ALL: [Heading; 4] = [Heading::North, Heading::East, Heading::South, Heading::West];

    /// The heading turned clockwise by `quarters` quarter turns.
    #[inline]
    pub fn turned(self, quarters: u8) -> Heading {
        Heading::ALL[(self as usize + quarters as usize) % 4]
    }

    /// The cell offset (dx, dy) of one step in this direction.
    #[inline]
    pub fn offset(self) -> (i32, i32) {
        match self {
            Heading::North => (0, -1),
            Heading::East => (1, 0),
            Heading::South => (0, 1),
            Heading::West => (-1, 0),
        }
    }

    /// The room-text arrow of a start facing this way (`^ > v <`).
    pub fn arrow(self) -> char {
        ['^', '>', 'v', '<'][self as usize]
    }

    /// The heading of a room-text arrow.
    pub fn from_arrow(c: char) -> Option<Heading> {
        ['^', '>', 'v', '<']
            .iter()
            .position(|&a| a == c)
            .map(|i| Heading::ALL[i])
    }

    /// A compass sensor mask (bit i: compass direction i·45° clockwise from north) read by a
    /// robot facing this way: bit i becomes the sensor i·45° clockwise from the heading.
    #[inline]
    pub fn relative_mask(self, compass: u8) -> u8 {
        compass.rotate_right(2 * self as u32)
    }

    /// The heading in radians, counter-clockwise from east with y up (for scenes).
    pub fn radians(self) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        match self {
            Heading::North => FRAC_PI_2,
            Heading::East => 0.0,
            Heading::South => -FRAC_PI_2,
            Heading::West => PI,
        }
    }
}

/// How the grid robot's heading works (`[grid] heading`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeadingModel {
    /// The robot has a heading: sensors read relative to it; MF moves ahead, MR / ML move
    /// to the robot's right / left and turn it that way; MB as [`BackMove`] says.
    #[default]
    Relative,
    /// Lazarus & Hu's representation: the heading is always north, F reads the cell to
    /// the north, MF / MB / MR / ML move north / south / east / west.
    Compass,
}

/// What MB does to the heading under the relative model (`[grid] back`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackMove {
    /// MB moves one cell back and turns the robot to face back.
    #[default]
    Turn,
    /// MB moves one cell back and keeps the heading (reversing).
    Keep,
}

impl HeadingModel {
    /// The sensor mask the program reads in a cell of compass mask `compass`.
    #[inline]
    pub fn mask(self, compass: u8, heading: Heading) -> u8 {
        match self {
            HeadingModel::Relative => heading.relative_mask(compass),
            HeadingModel::Compass => compass,
        }
    }

    /// Where a move goes (the compass direction) and the heading after it, if not blocked.
    #[inline]
    pub fn apply(self, m: Move, heading: Heading, back: BackMove) -> (Heading, Heading) {
        match self {
            HeadingModel::Compass => (Heading::North.turned(m.quarters()), Heading::North),
            HeadingModel::Relative => {
                let dir = heading.turned(m.quarters());
                let after = match (m, back) {
                    (Move::Back, BackMove::Keep) => heading,
                    _ => dir,
                };
                (dir, after)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_masks_rotate_with_the_heading() {
        // a wall to the compass north only (bit 0)
        assert_eq!(Heading::North.relative_mask(0b0000_0001), 0b0000_0001, "F");
        assert_eq!(Heading::East.relative_mask(0b0000_0001), 0b0100_0000, "L");
        assert_eq!(Heading::South.relative_mask(0b0000_0001), 0b0001_0000, "B");
        assert_eq!(Heading::West.relative_mask(0b0000_0001), 0b0000_0100, "R");
        // compass north-east (bit 1) seen facing west is back-right (bit 3)
        assert_eq!(Heading::West.relative_mask(0b0000_0010), 0b0000_1000);
    }

    #[test]
    fn side_moves_turn_the_robot_and_back_is_configurable() {
        let r = HeadingModel::Relative;
        assert_eq!(
            r.apply(Move::Right, Heading::East, BackMove::Turn),
            (Heading::South, Heading::South)
        );
        assert_eq!(
            r.apply(Move::Left, Heading::North, BackMove::Turn),
            (Heading::West, Heading::West)
        );
        assert_eq!(
            r.apply(Move::Forward, Heading::West, BackMove::Turn),
            (Heading::West, Heading::West)
        );
        assert_eq!(
            r.apply(Move::Back, Heading::East, BackMove::Turn),
            (Heading::West, Heading::West)
        );
        assert_eq!(
            r.apply(Move::Back, Heading::East, BackMove::Keep),
            (Heading::West, Heading::East)
        );
        let c = HeadingModel::Compass;
        assert_eq!(
            c.apply(Move::Right, Heading::South, BackMove::Turn),
            (Heading::East, Heading::North)
        );
        assert_eq!(c.mask(0b0000_0001, Heading::East), 0b0000_0001);
    }

    #[test]
    fn arrows_round_trip() {
        for h in Heading::ALL {
            assert_eq!(Heading::from_arrow(h.arrow()), Some(h));
        }
        assert_eq!(Heading::from_arrow('S'), None);
    }
}
