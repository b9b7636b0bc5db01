//! The scenes of `gepbot.envs`' `render_mode="rgb_array"`: what gepbot's SVG pictures draw
//! (the world's solids, its food, the robot; a grid room's walls and visited cells), as RGB
//! pixels.

use gep_sim::continuous::{ContinuousTask, Pose, Shape};
use gep_sim::grid::{Heading, WallFollowing};

/// An RGB image: width, height, rows of pixels top first.
pub(crate) type Image = (usize, usize, Vec<u8>);

const WHITE: [u8; 3] = [255, 255, 255];
const WALL: [u8; 3] = [60, 60, 60];
const FOOD: [u8; 3] = [40, 160, 60];
const ROBOT: [u8; 3] = [30, 90, 200];
const RAY: [u8; 3] = [230, 120, 40];
const VISITED: [u8; 3] = [200, 220, 250];

/// A canvas of pixels over a scene of `width` × `height` m (y up).
struct Canvas {
    w: usize,
    h: usize,
    scale: f32,
    data: Vec<u8>,
}

impl Canvas {
    fn new(width: f32, height: f32, pixels: usize) -> Self {
        let pixels = pixels.clamp(16, 4096);
        let scale = pixels as f32 / width.max(height).max(1e-3);
        let (w, h) = (
            ((width * scale).round() as usize).max(1),
            ((height * scale).round() as usize).max(1),
        );
        Canvas {
            w,
            h,
            scale,
            data: WHITE.repeat(w * h),
        }
    }

    /// Paints the pixel whose centre is at scene point (x, y).
    fn put(&mut self, px: usize, py: usize, c: [u8; 3]) {
        if px < self.w && py < self.h {
            let i = 3 * ((self.h - 1 - py) * self.w + px);
            self.data[i..i + 3].copy_from_slice(&c);
        }
    }

    /// The pixel range covering scene span [a, b] along an axis of `n` pixels.
    fn span(&self, a: f32, b: f32, n: usize) -> std::ops::Range<usize> {
        let lo = (a * self.scale).floor().max(0.0) as usize;
        let hi = ((b * self.scale).ceil().max(0.0) as usize).min(n);
        lo..hi.max(lo)
    }

    fn fill(&mut self, inside: impl Fn(f32, f32) -> bool, bounds: [f32; 4], c: [u8; 3]) {
        let [x0, y0, x1, y1] = bounds;
        for py in self.span(y0, y1, self.h) {
            for px in self.span(x0, x1, self.w) {
                let (x, y) = (
                    (px as f32 + 0.5) / self.scale,
                    (py as f32 + 0.5) / self.scale,
                );
                if inside(x, y) {
                    self.put(px, py, c);
                }
            }
        }
    }

    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, c: [u8; 3]) {
        // at least a pixel wide: a thin segment still shows
        let m = 0.5 / self.scale;
        let (x, y, w, h) = (x - m, y - m, w + 2.0 * m, h + 2.0 * m);
        self.fill(|_, _| true, [x, y, x + w, y + h], c);
    }

    fn disc(&mut self, cx: f32, cy: f32, r: f32, c: [u8; 3]) {
        let inside = |x: f32, y: f32| (x - cx).powi(2) + (y - cy).powi(2) <= r * r;
        self.fill(inside, [cx - r, cy - r, cx + r, cy + r], c);
    }

    fn line(&mut self, a: (f32, f32), b: (f32, f32), c: [u8; 3]) {
        let n = (((b.0 - a.0).hypot(b.1 - a.1) * self.scale).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f32 / n as f32;
            let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if x >= 0.0 && y >= 0.0 {
                self.put((x * self.scale) as usize, (y * self.scale) as usize, c);
            }
        }
    }
}

/// A continuous task's scene, with the robot at its pose with its 8 readings as rays and
/// the food sources not eaten, when an episode is under way.
pub(crate) fn continuous(
    t: &ContinuousTask,
    robot: Option<(Pose, Vec<f32>, Vec<bool>)>,
    pixels: usize,
) -> Image {
    let world = t.world();
    let mut c = Canvas::new(world.width, world.height, pixels);
    for s in world.solids() {
        match s {
            Shape::Box { x, y, w, h } => c.rect(x, y, w, h, WALL),
            Shape::Disc { x, y, r } => c.disc(x, y, r, WALL),
            Shape::Segment { x1, y1, x2, y2 } => c.line((x1, y1), (x2, y2), WALL),
        }
    }
    let eaten = robot.as_ref().map(|r| r.2.clone()).unwrap_or_default();
    for (k, f) in world.food.iter().enumerate() {
        if !eaten.get(k).copied().unwrap_or(false) {
            c.disc(f[0], f[1], world.food_radius, FOOD);
        }
    }
    if let Some((pose, readings, _)) = robot {
        let r = t.robot().radius;
        for (&d, &a) in readings.iter().zip(&t.sensors().angles) {
            let (s, co) = (pose.theta + a).sin_cos();
            let from = (pose.x + r * co, pose.y + r * s);
            c.line(from, (from.0 + d * co, from.1 + d * s), RAY);
        }
        c.disc(pose.x, pose.y, r, ROBOT);
        let (s, co) = pose.theta.sin_cos();
        c.line((pose.x, pose.y), (pose.x + r * co, pose.y + r * s), WHITE);
    }
    (c.w, c.h, c.data)
}

/// A grid room: its walls, the cells visited and the robot with its heading, when a walk is
/// under way.
pub(crate) fn grid(
    t: &WallFollowing,
    walk: Option<(usize, Heading, Vec<bool>)>,
    pixels: usize,
) -> Image {
    let room = t.room();
    let (w, h) = (room.width(), room.height());
    let mut c = Canvas::new(w as f32, h as f32, pixels);
    // row 0 is the top row of the room's text
    let at = |cell: usize| ((cell % w) as f32, (h - 1 - cell / w) as f32);
    for cell in 0..w * h {
        let (x, y) = at(cell);
        if room.is_wall(cell) {
            c.fill(|_, _| true, [x, y, x + 1.0, y + 1.0], WALL);
        }
    }
    if let Some((cell, heading, visited)) = walk {
        for (k, _) in visited.iter().enumerate().filter(|(_, v)| **v) {
            let (x, y) = at(k);
            c.fill(|_, _| true, [x, y, x + 1.0, y + 1.0], VISITED);
        }
        let (x, y) = at(cell);
        c.disc(x + 0.5, y + 0.5, 0.35, ROBOT);
        let (dx, dy) = heading.offset();
        // a grid offset's dy counts rows down
        c.line(
            (x + 0.5, y + 0.5),
            (x + 0.5 + 0.45 * dx as f32, y + 0.5 - 0.45 * dy as f32),
            WHITE,
        );
    }
    (c.w, c.h, c.data)
}
