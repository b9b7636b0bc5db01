//! SVG pictures of a continuous world with the path of a recorded episode.

use std::fmt::Write;

use super::world::{Pose, Shape, World};

/// The world (walls, obstacles, food, scoring cells, start poses as arrows in their heading)
/// and `path` (its start a blue dot), 40 px per metre, y up.
pub fn render_svg(world: &World, path: &[Pose], radius: f32) -> String {
    let s = 40.0;
    let (w, h) = (world.width * s, world.height * s);
    let m = 20.0;
    let y = |v: f32| h - v * s + m;
    let x = |v: f32| v * s + m;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}">"#,
        w + 2.0 * m,
        h + 2.0 * m,
        w + 2.0 * m,
        h + 2.0 * m
    );
    let _ = writeln!(out, r#"<title>{}</title>"#, world.name);
    let _ = writeln!(
        out,
        r##"<defs><marker id="head" markerWidth="6" markerHeight="6" refX="3" refY="3" orient="auto"><path d="M0,0 L6,3 L0,6 z" fill="#fb8c00"/></marker></defs>"##
    );
    let _ = writeln!(
        out,
        r##"<rect x="{m}" y="{m}" width="{w}" height="{h}" fill="#fafafa" stroke="#333" stroke-width="4"/>"##
    );
    if let Some(c) = world.cell_size {
        for &[i, j] in &world.wall_cells {
            let _ = writeln!(
                out,
                r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#e3f2fd"/>"##,
                x(i as f32 * c),
                y((j as f32 + 1.0) * c),
                c * s,
                c * s
            );
        }
    }
    for o in &world.obstacles {
        match *o {
            Shape::Box {
                x: bx,
                y: by,
                w: bw,
                h: bh,
            } => {
                let _ = writeln!(
                    out,
                    r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#777"/>"##,
                    x(bx),
                    y(by + bh),
                    bw * s,
                    bh * s
                );
            }
            Shape::Disc { x: cx, y: cy, r } => {
                let _ = writeln!(
                    out,
                    r##"<circle cx="{}" cy="{}" r="{}" fill="#777"/>"##,
                    x(cx),
                    y(cy),
                    r * s
                );
            }
            Shape::Segment { x1, y1, x2, y2 } => {
                let _ = writeln!(
                    out,
                    r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#777" stroke-width="4"/>"##,
                    x(x1),
                    y(y1),
                    x(x2),
                    y(y2)
                );
            }
        }
    }
    for f in &world.food {
        let _ = writeln!(
            out,
            r##"<circle cx="{}" cy="{}" r="{}" fill="#43a047"/>"##,
            x(f[0]),
            y(f[1]),
            world.food_radius * s
        );
    }
    for p in &world.starts {
        let (tx, ty) = (p.x + 0.5 * p.theta.cos(), p.y + 0.5 * p.theta.sin());
        let _ = writeln!(
            out,
            r##"<g class="start"><circle cx="{}" cy="{}" r="4" fill="#fb8c00"/><line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#fb8c00" stroke-width="2" marker-end="url(#head)"/></g>"##,
            x(p.x),
            y(p.y),
            x(p.x),
            y(p.y),
            x(tx),
            y(ty)
        );
    }
    if let (Some(first), Some(last)) = (path.first(), path.last()) {
        let points: Vec<String> = path
            .iter()
            .map(|p| format!("{:.1},{:.1}", x(p.x), y(p.y)))
            .collect();
        let _ = writeln!(
            out,
            r##"<polyline points="{}" fill="none" stroke="#e53935" stroke-width="2"/>"##,
            points.join(" ")
        );
        let _ = writeln!(
            out,
            r##"<circle cx="{}" cy="{}" r="6" fill="#1e88e5"/>"##,
            x(first.x),
            y(first.y)
        );
        let (hx, hy) = (
            last.x + radius * last.theta.cos(),
            last.y + radius * last.theta.sin(),
        );
        let _ = writeln!(
            out,
            r##"<circle cx="{}" cy="{}" r="{}" fill="none" stroke="#000" stroke-width="2"/><line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#000" stroke-width="2"/>"##,
            x(last.x),
            y(last.y),
            radius * s,
            x(last.x),
            y(last.y),
            x(hx),
            y(hy)
        );
    }
    out.push_str("</svg>\n");
    out
}
