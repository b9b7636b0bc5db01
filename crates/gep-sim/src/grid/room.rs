//! Grid rooms: walls, free cells, start cells, and the per-cell sensor masks.

use serde::{Deserialize, Serialize};

use super::heading::Heading;
use crate::error::SimError;

/// Names of the built-in rooms.
pub const BUILTIN_ROOMS: [&str; 5] = ["room1", "room2", "room3", "room4", "room5"];

const ROOM_TEXT: [&str; 5] = [
    include_str!("rooms/room1.txt"),
    include_str!("rooms/room2.txt"),
    include_str!("rooms/room3.txt"),
    include_str!("rooms/room4.txt"),
    include_str!("rooms/room5.txt"),
];

/// A start of the wall-following task: a free cell and the robot's heading there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Start {
    /// The cell (index y·width + x).
    pub cell: usize,
    /// The heading the robot starts with.
    pub heading: Heading,
}

/// A grid room: `#` wall, `.` free, `^ > v <` a start cell and its heading, `S` a start cell
/// whose heading is along the wall with the wall on the robot's left (starts in reading
/// order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RoomText", into = "RoomText")]
pub struct Room {
    name: String,
    width: usize,
    height: usize,
    walls: Vec<bool>,
    starts: Vec<Start>,
    sensors: Vec<u8>,
    adjacent: Vec<bool>,
}

/// The text form of a room, as written in TOML (`name`, `grid`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoomText {
    /// The room's name.
    pub name: String,
    /// Rows of `#` (wall), `.` (free), `^ > v <` (start facing north, east, south, west)
    /// and `S` (start facing along the wall, the wall on the robot's left).
    pub grid: String,
}

impl TryFrom<RoomText> for Room {
    type Error = SimError;
    fn try_from(t: RoomText) -> Result<Self, SimError> {
        Room::parse(&t.name, &t.grid)
    }
}

impl From<Room> for RoomText {
    fn from(r: Room) -> Self {
        RoomText {
            grid: r.to_text(),
            name: r.name,
        }
    }
}

/// Compass offsets of the sensors F, FR, R, BR, B, BL, L, FL of a robot facing north (y grows
/// south); other headings rotate the mask ([`Heading::relative_mask`]).
pub(crate) const OFFSETS: [(i32, i32); 8] = [
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
];

impl Room {
    /// One of rooms 1-5 (`room1` … `room5`).
    pub fn builtin(name: &str) -> Result<Room, SimError> {
        let i = BUILTIN_ROOMS
            .iter()
            .position(|&n| n == name)
            .ok_or_else(|| SimError::UnknownWorld {
                name: name.to_string(),
                known: BUILTIN_ROOMS.join(", "),
            })?;
        Room::parse(name, ROOM_TEXT[i])
    }

    /// Parses a room from rows of `#` (wall), `.` (free), `^ > v <` (a start and its heading)
    /// and `S` (a start along the wall, the wall on the robot's left).
    pub fn parse(name: &str, text: &str) -> Result<Room, SimError> {
        let err = |reason: String| SimError::World {
            name: name.to_string(),
            reason,
        };
        let rows: Vec<&str> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.chars().count());
        if width < 3 || height < 3 {
            return Err(err("a room needs at least 3 rows of 3 cells".into()));
        }
        let mut walls = Vec::with_capacity(width * height);
        let mut starts: Vec<(usize, Option<Heading>)> = Vec::new();
        for (y, row) in rows.iter().enumerate() {
            if row.chars().count() != width {
                return Err(err(format!(
                    "row {} has {} cells, row 1 has {width}",
                    y + 1,
                    row.chars().count()
                )));
            }
            for (x, ch) in row.chars().enumerate() {
                match ch {
                    '#' => walls.push(true),
                    '.' => walls.push(false),
                    'S' => {
                        starts.push((y * width + x, None));
                        walls.push(false);
                    }
                    c if Heading::from_arrow(c).is_some() => {
                        starts.push((y * width + x, Heading::from_arrow(c)));
                        walls.push(false);
                    }
                    other => {
                        return Err(err(format!(
                            "row {} column {}: {other:?} is not '#', '.', a start arrow '^ > v <' or 'S'",
                            y + 1,
                            x + 1
                        )));
                    }
                }
            }
        }
        if starts.is_empty() {
            return Err(err(
                "no start cell: mark at least one free cell with its heading '^ > v <' (or 'S')"
                    .into(),
            ));
        }
        let mut room = Room {
            name: name.to_string(),
            width,
            height,
            walls,
            starts: Vec::new(),
            sensors: Vec::new(),
            adjacent: Vec::new(),
        };
        room.sensors = (0..width * height).map(|c| room.compute_mask(c)).collect();
        room.adjacent = (0..width * height)
            .map(|c| !room.walls[c] && room.sensors[c] != 0)
            .collect();
        for (cell, heading) in starts {
            let heading = match heading {
                Some(h) => h,
                None => room.along_the_wall(cell),
            };
            let (x, y) = (cell % width + 1, cell / width + 1);
            if room.blocked(cell, heading) {
                return Err(err(format!(
                    "the start in row {y} column {x} faces a wall ('{}'): turn it along the wall, the wall on the robot's left",
                    heading.arrow()
                )));
            }
            room.starts.push(Start { cell, heading });
        }
        Ok(room)
    }

    /// Whether the cell ahead of a robot in `cell` facing `heading` is a wall.
    fn blocked(&self, cell: usize, heading: Heading) -> bool {
        let (dx, dy) = heading.offset();
        self.neighbour(cell, dx, dy).is_none_or(|n| self.walls[n])
    }

    /// The heading of an `S` start: the first (clockwise from north) with the cell ahead
    /// free and a wall on the robot's left (L, else FL or BL), else the first free one.
    fn along_the_wall(&self, cell: usize) -> Heading {
        const L: u8 = 1 << 6;
        const SIDE: u8 = 1 << 5 | 1 << 7;
        let free: Vec<Heading> = Heading::ALL
            .into_iter()
            .filter(|&h| !self.blocked(cell, h))
            .collect();
        let left = |bits: u8| {
            free.iter()
                .copied()
                .find(|h| h.relative_mask(self.sensors[cell]) & bits != 0)
        };
        left(L)
            .or_else(|| left(SIDE))
            .or_else(|| free.first().copied())
            .unwrap_or(Heading::North)
    }

    fn compute_mask(&self, cell: usize) -> u8 {
        let (x, y) = ((cell % self.width) as i32, (cell / self.width) as i32);
        OFFSETS.iter().enumerate().fold(0u8, |m, (i, (dx, dy))| {
            let (nx, ny) = (x + dx, y + dy);
            let out = nx < 0 || ny < 0 || nx >= self.width as i32 || ny >= self.height as i32;
            let wall = out || self.walls[ny as usize * self.width + nx as usize];
            m | (u8::from(wall) << i)
        })
    }

    /// The room's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Width in cells, walls included.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells, walls included.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Whether a cell (index y·width + x) is a wall.
    #[inline]
    pub fn is_wall(&self, cell: usize) -> bool {
        self.walls[cell]
    }

    /// Whether a free cell has a wall among its 8 neighbours.
    #[inline]
    pub fn is_wall_adjacent(&self, cell: usize) -> bool {
        self.adjacent[cell]
    }

    /// The compass sensor mask of a cell: bit i set when sensor i (F, FR, R, BR, B, BL, L, FL)
    /// of a robot facing north sees a wall.
    #[inline]
    pub fn sensor_mask(&self, cell: usize) -> u8 {
        self.sensors[cell]
    }

    /// The starts (cell and heading), in order.
    pub fn starts(&self) -> &[Start] {
        &self.starts
    }

    /// Number of free wall-adjacent cells.
    pub fn wall_adjacent_count(&self) -> usize {
        self.adjacent.iter().filter(|&&a| a).count()
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.walls.iter().filter(|&&w| !w).count()
    }

    /// The neighbour of `cell` one step in compass direction (dx, dy), if inside the room.
    #[inline]
    pub fn neighbour(&self, cell: usize, dx: i32, dy: i32) -> Option<usize> {
        let (x, y) = (
            (cell % self.width) as i32 + dx,
            (cell / self.width) as i32 + dy,
        );
        (x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height)
            .then(|| y as usize * self.width + x as usize)
    }

    /// The room as rows of `#`, `.` and start arrows `^ > v <`.
    pub fn to_text(&self) -> String {
        let mut s = String::with_capacity((self.width + 1) * self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                let c = y * self.width + x;
                s.push(if self.walls[c] {
                    '#'
                } else if let Some(st) = self.starts.iter().find(|s| s.cell == c) {
                    st.heading.arrow()
                } else {
                    '.'
                });
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rooms_have_the_studys_wall_adjacent_cells() {
        let counts: Vec<usize> = BUILTIN_ROOMS
            .iter()
            .map(|n| Room::builtin(n).unwrap().wall_adjacent_count())
            .collect();
        assert_eq!(counts, vec![60, 64, 68, 72, 76]);
        for n in BUILTIN_ROOMS {
            let r = Room::builtin(n).unwrap();
            assert_eq!((r.width(), r.height()), (18, 18));
            assert_eq!(r.starts().len(), 10);
            for s in r.starts() {
                assert!(r.is_wall_adjacent(s.cell), "{n}");
                let rel = s.heading.relative_mask(r.sensor_mask(s.cell));
                assert_eq!(rel & 1, 0, "{n}: a start faces a free cell");
                assert_ne!(rel & 1 << 6, 0, "{n}: the wall is on the robot's left");
            }
        }
        assert_eq!(Room::builtin("room1").unwrap().free_count(), 256);
    }

    #[test]
    fn each_room_adds_one_extrusion_to_the_last() {
        for w in BUILTIN_ROOMS.windows(2) {
            let (a, b) = (Room::builtin(w[0]).unwrap(), Room::builtin(w[1]).unwrap());
            let added = (0..a.walls.len())
                .filter(|&c| b.walls[c] && !a.walls[c])
                .count();
            let removed = (0..a.walls.len())
                .filter(|&c| a.walls[c] && !b.walls[c])
                .count();
            assert!(added > 0 && removed == 0, "{} → {}", w[0], w[1]);
        }
    }

    #[test]
    fn sensor_masks_follow_the_compass() {
        let r = Room::builtin("room1").unwrap();
        // (1,1): walls N, NE, W, NW, SW → bits F, FR, L, FL, BL
        let m = r.sensor_mask(18 + 1);
        assert_eq!(m, 0b1110_0011);
        assert_eq!(r.sensor_mask(5 * 18 + 5), 0, "the middle sees nothing");
    }

    #[test]
    fn malformed_rooms_say_where() {
        let e = Room::parse("mine", "###\n#x#\n###")
            .unwrap_err()
            .to_string();
        assert!(e.contains("mine") && e.contains("row 2 column 2"), "{e}");
        assert!(
            Room::parse("mine", "###\n#.#\n###")
                .unwrap_err()
                .to_string()
                .contains("start")
        );
        assert!(Room::parse("mine", "####\n#S#\n###").is_err());
        let e = Room::parse("mine", "#####\n#^..#\n#####")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 2 column 2") && e.contains("faces a wall"),
            "{e}"
        );
        let r = Room::parse("mine", "#####\n#S..#\n#...#\n#####").unwrap();
        assert_eq!(r.starts()[0].heading, Heading::East, "along the north wall");
        assert!(
            Room::builtin("room9")
                .unwrap_err()
                .to_string()
                .contains("room1, room2")
        );
        let r = Room::parse("mine", "#####\n#S..#\n#####").unwrap();
        assert_eq!(Room::parse("mine", &r.to_text()).unwrap(), r);
    }
}
