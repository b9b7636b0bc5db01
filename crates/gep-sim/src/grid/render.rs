//! ASCII pictures of a grid room with the cells a run visited.

use super::room::Room;
use super::task::GridStep;

/// The room with `#` walls, `o` visited wall-adjacent cells, `x` visited cells away from the
/// walls, `S` the start, `R` where the robot ended and `!` cells where it collided.
pub fn render_ascii(room: &Room, start: usize, path: &[GridStep]) -> String {
    let mut chars: Vec<char> = (0..room.width() * room.height())
        .map(|c| if room.is_wall(c) { '#' } else { '.' })
        .collect();
    for s in path {
        chars[s.cell] = if s.collision {
            '!'
        } else if room.is_wall_adjacent(s.cell) {
            'o'
        } else {
            'x'
        };
    }
    chars[start] = 'S';
    if let Some(last) = path.last() {
        chars[last.cell] = 'R';
    }
    chars
        .chunks(room.width())
        .map(|row| row.iter().collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}
