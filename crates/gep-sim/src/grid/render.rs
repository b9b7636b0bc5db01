//! ASCII pictures of a grid room with the cells a run visited.

use super::room::Room;
use super::task::GridStep;

/// The room with `#` walls, `o` visited wall-adjacent cells, `x` visited cells away from the
/// walls, `S` the start, an arrow `^ > v <` where the robot ended (its heading) and `!` cells
/// where it collided.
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
        chars[last.cell] = last.heading.arrow();
    }
    chars
        .chunks(room.width())
        .map(|row| row.iter().collect::<String>())
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// The room as SVG (24 px per cell): walls dark, wall-adjacent cells tinted, starts marked
/// with their heading (`^ > v <`), and the cells of `path` joined by a line, its first cell
/// ringed.
pub fn render_room_svg(room: &Room, path: &[usize]) -> String {
    use std::fmt::Write;
    let s = 24;
    let (w, h) = (room.width() * s, room.height() * s);
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    let _ = write!(out, "\n<title>{}</title>\n", room.name());
    for c in 0..room.width() * room.height() {
        let (x, y) = ((c % room.width()) * s, (c / room.width()) * s);
        let fill = if room.is_wall(c) {
            "#444"
        } else if room.starts().iter().any(|s| s.cell == c) {
            "#90caf9"
        } else if room.is_wall_adjacent(c) {
            "#e3f2fd"
        } else {
            "#fafafa"
        };
        let _ = writeln!(
            out,
            r##"<rect x="{x}" y="{y}" width="{s}" height="{s}" fill="{fill}" stroke="#ddd"/>"##
        );
    }
    for st in room.starts() {
        let (x, y) = ((st.cell % room.width()) * s, (st.cell / room.width()) * s);
        let _ = writeln!(
            out,
            r##"<text class="start" x="{}" y="{}" font-size="16" font-family="sans-serif" text-anchor="middle" fill="#0d47a1">{}</text>"##,
            x + s / 2,
            y + s * 3 / 4,
            match st.heading.arrow() {
                '<' => "&lt;".to_string(),
                '>' => "&gt;".to_string(),
                c => c.to_string(),
            }
        );
    }
    if let Some(&first) = path.first() {
        let _ = writeln!(
            out,
            r##"<circle cx="{}" cy="{}" r="{}" fill="none" stroke="#e53935" stroke-width="3"/>"##,
            (first % room.width()) * s + s / 2,
            (first / room.width()) * s + s / 2,
            s / 2 - 2
        );
    }
    if !path.is_empty() {
        let points: Vec<String> = path
            .iter()
            .map(|&c| {
                format!(
                    "{},{}",
                    (c % room.width()) * s + s / 2,
                    (c / room.width()) * s + s / 2
                )
            })
            .collect();
        let _ = writeln!(
            out,
            r##"<polyline points="{}" fill="none" stroke="#e53935" stroke-width="3"/>"##,
            points.join(" ")
        );
    }
    out.push_str("</svg>\n");
    out
}
