//! The dynamic mode: the robot as a 50 kg rapier2d rigid body whose velocities are targets
//! each step, contacts resolved by rapier's full pipeline, sensors cast with parry on the
//! colliders as rapier's query pipeline casts them. While the body is clear of every solid
//! (no contact is possible within the step), the step is the integration rapier's solver does
//! for a free body, done here without the pipeline: the same operations in the same order, so
//! the same floats. The test `clear_steps_off_the_pipeline_give_rapiers_poses_bit_for_bit`
//! holds this to the full pipeline: a rapier whose solver changes fails it.

use rapier2d::prelude::*;

use super::geometry::box_distance_squared;
use super::robot::{Advance, Body, SENSOR_ANGLES, wrap};
use super::world::{Pose, Shape, World};

/// A rapier2d world holding the static solids and the robot body.
pub struct DynamicBody {
    world: PhysicsWorld,
    robot: RigidBodyHandle,
    collider: ColliderHandle,
    radius: f32,
    /// Every static solid: its bounds, pose and shape, as rapier's colliders hold them.
    solids: Vec<StaticSolid>,
    /// The body's state while it moves clear of the solids; rapier's copy is then behind.
    free: Option<FreeBody>,
    /// Whether clear steps skip the pipeline (off: every step goes through rapier).
    shortcut: bool,
    /// The robot's leaf in rapier's broad phase, as rapier keeps it (followed on every step).
    leaf: Option<Leaf>,
    /// The leaf rapier's tree holds while the body is free (the one it had when it left).
    left_with: Option<Leaf>,
    /// Whether rapier has stepped (its first step builds the broad phase's tree).
    stepped: bool,
    /// The bits of the position the sensors last read from, and its squared distance to the
    /// nearest solid (the clearance test of the step that follows reads it again).
    nearest: Option<([u32; 2], f32)>,
    /// The sensors' directions (rad from the heading).
    angles: [f32; 8],
}

/// A broad-phase leaf: the collider's AABB when the leaf was last updated, and the leaf's
/// box (that AABB grown by the change-detection margin). rapier updates a leaf only when the
/// collider's AABB leaves the box, so which contact pairs exist depends on this history.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Leaf {
    aabb: Aabb,
    fat: Aabb,
}

/// A static collider, cast against directly (rapier's query pipeline does the same per
/// collider, through its BVH).
struct StaticSolid {
    bounds: [f32; 4],
    pose: Pose2,
    shape: SharedShape,
}

/// The robot's rapier state while it is stepped without the pipeline.
#[derive(Clone, Copy, Debug)]
struct FreeBody {
    pose: Pose2,
    linvel: Vector,
    angvel: f32,
}

impl FreeBody {
    /// One step of `dt` as rapier's staged solver takes it for a body with no contact, no
    /// force and no damping: `substeps` linearised integrations of `dt / substeps`, the
    /// solver's speed caps applied before each, and its centre-of-mass frame on the way in
    /// and out (rapier2d 0.36, `staged_island_solver/worker.rs`).
    fn step(&mut self, dt: f32, substeps: usize, max_linvel: f32) {
        let sub = dt / substeps as f32;
        let max_angvel = std::f32::consts::FRAC_PI_4 * if dt == 0.0 { 0.0 } else { 1.0 / dt };
        let mut pose = self.pose.prepend_translation(Vector::ZERO);
        let (mut lin, mut ang) = (self.linvel, self.angvel);
        for _ in 0..substeps {
            let n = lin.length();
            if n > max_linvel {
                lin *= max_linvel / n;
            }
            if ang.abs() > max_angvel {
                ang = ang.signum() * max_angvel;
            }
            let dang = ang * sub;
            let (re, im) = (pose.rotation.re, pose.rotation.im);
            pose.rotation = Rotation::from_cos_sin_unchecked(re - dang * im, im + dang * re);
            pose.rotation.normalize_mut();
            pose.translation += lin * sub;
        }
        self.pose = pose.prepend_translation(-Vector::ZERO);
        self.linvel = lin * (1.0 / (1.0 + dt * 0.0));
        self.angvel = ang * (1.0 / (1.0 + dt * 0.0));
    }
}

impl DynamicBody {
    /// Builds the physics world of `world` with a robot of `radius` and `mass`.
    pub fn new(world: &World, radius: f32, mass: f32, dt: f32) -> Self {
        let (mut w, solids) = physics_world(world, dt);
        let (body, collider) = robot_body(radius, mass);
        let (robot, collider) = w.insert(body, collider);
        DynamicBody {
            world: w,
            robot,
            collider,
            radius,
            solids,
            free: None,
            shortcut: true,
            leaf: None,
            left_with: None,
            stepped: false,
            nearest: None,
            angles: SENSOR_ANGLES,
        }
    }

    /// The same body, its sensors looking at `angles` (rad from the heading).
    pub fn with_sensors(mut self, angles: [f32; 8]) -> Self {
        self.angles = angles;
        self
    }

    /// Follows rapier's broad phase as it meets the robot's collider at body pose `pose`
    /// (`BroadPhaseBvh::set_aabb` and `update`: the leaf moves only when the AABB leaves it).
    fn meet(&mut self, pose: Pose2) {
        let co = &self.world.colliders[self.collider];
        let at = match co.position_wrt_parent() {
            Some(rel) => pose * *rel,
            None => pose,
        };
        let params = &self.world.integration_parameters;
        let aabb = co
            .shape()
            .compute_aabb(&at)
            .loosened(co.contact_skin() + params.prediction_distance() / 2.0);
        let Some(l) = &self.leaf else {
            // a new leaf is the AABB itself, not grown
            self.leaf = Some(Leaf { aabb, fat: aabb });
            return;
        };
        if l.fat.mins.cmple(aabb.mins).all() && l.fat.maxs.cmpge(aabb.maxs).all() {
            return;
        }
        let skin = if self.world.broad_phase.adaptive_change_detection_margin {
            (aabb.extents().min_element() * 0.125)
                .clamp(0.04 * params.length_unit, 0.25 * params.length_unit)
        } else {
            0.04 * params.length_unit
        };
        let fat = Aabb::new(
            aabb.mins - Vector::splat(skin),
            aabb.maxs + Vector::splat(skin),
        );
        self.leaf = Some(Leaf { aabb, fat });
    }

    /// The same body with every step through rapier's pipeline (the reference the clear
    /// steps are tested against).
    pub fn pipeline_only(mut self) -> Self {
        self.shortcut = false;
        self
    }

    /// Whether a body at (x, y) moving at speed `v` for `dt` stays clear of every solid by
    /// more than rapier's contact prediction distance, with room to spare.
    fn clear(&self, x: f32, y: f32, v: f32, dt: f32) -> bool {
        let margin = self.radius + 2.0 * v.abs() * dt + 0.1;
        let nearest = match self.nearest {
            Some((bits, d2)) if bits == [x.to_bits(), y.to_bits()] => d2,
            _ => nearest_of(
                self.solids
                    .iter()
                    .map(|s| box_distance_squared(&s.bounds, Vector::new(x, y))),
            ),
        };
        nearest > margin * margin
    }

    /// The body's pose as rapier holds it (or would, had it stepped the clear steps).
    fn pose2(&self) -> Pose2 {
        match &self.free {
            Some(f) => f.pose,
            None => *self.world.bodies[self.robot].position(),
        }
    }

    /// Hands a free body back to rapier in the state rapier would have reached itself:
    /// the body's pose and velocities, and its broad-phase leaf.
    fn take_up(&mut self) {
        let Some(f) = self.free.take() else {
            return;
        };
        let rb = &mut self.world.bodies[self.robot];
        rb.set_position(f.pose, true);
        rb.set_linvel(f.linvel, true);
        rb.set_angvel(f.angvel, true);
        let (Some(now), Some(then)) = (self.leaf, self.left_with.take()) else {
            return;
        };
        if now != then {
            let params = &self.world.integration_parameters;
            if then.fat.contains(&now.aabb) {
                // the tree would keep its leaf: move it away first
                let away = Aabb::new(
                    then.fat.maxs + Vector::splat(1.0),
                    then.fat.maxs + Vector::splat(2.0),
                );
                self.world.broad_phase.set_aabb(params, self.collider, away);
            }
            self.world
                .broad_phase
                .set_aabb(params, self.collider, now.aabb);
        }
    }

    /// The ray of a sensor looking at `angle` from the rim of the robot centred at (x, y).
    fn rim_ray(&self, x: f32, y: f32, angle: f32) -> Ray {
        let (s, c) = angle.sin_cos();
        Ray::new(
            Vector::new(x + self.radius * c, y + self.radius * s),
            Vector::new(c, s),
        )
    }

    /// The readings through rapier's query pipeline (the reference for [`Body::sense`]).
    fn sense_through_rapier(&self, range: f32, out: &mut [f32; 8]) {
        let Pose { x, y, theta } = self.pose();
        let qp = self
            .world
            .query_pipeline_with_filter(QueryFilter::default().exclude_rigid_body(self.robot));
        for (o, a) in out.iter_mut().zip(self.angles) {
            let ray = self.rim_ray(x, y, theta + a);
            *o = qp
                .cast_ray(&ray, range, true)
                .map_or(range, |(_, t)| t.min(range));
        }
    }

    fn touching(&self) -> bool {
        self.free.is_none()
            && self
                .world
                .narrow_phase
                .contact_pairs_with(self.collider)
                .any(|p| p.has_any_active_contact())
    }
}

impl Body for DynamicBody {
    fn reset(&mut self, pose: Pose) {
        self.take_up();
        let at = Pose2::new(Vector::new(pose.x, pose.y), pose.theta);
        self.world.bodies[self.robot].set_position(at, true);
        if self.stepped {
            // the next step's broad phase meets the moved collider
            self.meet(at);
        }
        let rb = &mut self.world.bodies[self.robot];
        rb.set_linvel(Vector::ZERO, true);
        rb.set_angvel(0.0, true);
    }

    fn pose(&self) -> Pose {
        let p = self.pose2();
        Pose {
            x: p.translation.x,
            y: p.translation.y,
            theta: wrap(p.rotation.angle()),
        }
    }

    fn sense(&mut self, range: f32, out: &mut [f32; 8]) {
        let Pose { x, y, theta } = self.pose();
        if !self.shortcut {
            return self.sense_through_rapier(range, out);
        }
        // the solids a ray from the rim can reach: their bounds within range + radius
        let reach = range + self.radius;
        let at = Vector::new(x, y);
        let mut near = [0u16; 64];
        let mut n = 0;
        let mut nearest = f32::INFINITY;
        self.nearest = None;
        for (k, s) in self.solids.iter().enumerate() {
            let d2 = box_distance_squared(&s.bounds, at);
            nearest = nearest_of([nearest, d2]);
            if d2 <= reach * reach * (1.0 + 1e-5) {
                if n == near.len() {
                    return self.sense_through_rapier(range, out);
                }
                near[n] = k as u16;
                n += 1;
            }
        }
        self.nearest = Some(([x.to_bits(), y.to_bits()], nearest));
        for (o, a) in out.iter_mut().zip(self.angles) {
            let ray = self.rim_ray(x, y, theta + a);
            let mut best = range;
            for &k in &near[..n] {
                let solid = &self.solids[k as usize];
                if let Some(t) = solid.shape.cast_ray(&solid.pose, &ray, best, true) {
                    best = best.min(t);
                }
            }
            *o = best;
        }
    }

    fn advance(&mut self, v: f32, omega: f32, turn: f32, dt: f32) -> Advance {
        let before = self.pose();
        let mut pose = self.pose2();
        if turn != 0.0 {
            // an action turns the heading at once, as in the kinematic model
            pose = Pose2::new(Vector::new(before.x, before.y), before.theta + turn);
        }
        let heading = before.theta + turn + omega * dt;
        let linvel = Vector::new(v * heading.cos(), v * heading.sin());
        let params = &self.world.integration_parameters;
        let (world_dt, substeps) = (params.dt, params.num_solver_iterations);
        let max_linvel = params.max_linear_velocity();
        let first = !self.stepped;
        self.stepped = true;
        if self.shortcut && !first && world_dt == dt && self.clear(before.x, before.y, v, dt) {
            let mut f = FreeBody {
                pose,
                linvel,
                angvel: omega,
            };
            if self.free.is_none() {
                self.left_with = self.leaf;
            }
            if turn != 0.0 {
                self.meet(pose);
            }
            f.step(dt, substeps, max_linvel);
            self.free = Some(f);
            self.meet(f.pose);
        } else {
            self.take_up();
            let rb = &mut self.world.bodies[self.robot];
            let moved_by_hand = turn != 0.0 || first;
            if turn != 0.0 {
                rb.set_position(pose, true);
            }
            rb.set_linvel(linvel, true);
            rb.set_angvel(omega, true);
            if moved_by_hand {
                self.meet(pose);
            }
            self.world.step();
            let after = *self.world.bodies[self.robot].position();
            self.meet(after);
        }
        let after = self.pose();
        let moved = ((after.x - before.x).powi(2) + (after.y - before.y).powi(2)).sqrt();
        Advance {
            collided: self.touching(),
            moved,
        }
    }
}

/// A rapier2d world of `world`'s static solids without gravity, stepping `dt`, and the
/// solids as its colliders hold them.
fn physics_world(world: &World, dt: f32) -> (PhysicsWorld, Vec<StaticSolid>) {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    w.integration_parameters.dt = dt;
    let ground = w.insert_body(RigidBodyBuilder::fixed());
    for s in world.solids() {
        let c = match s {
            Shape::Box { x, y, w, h } => ColliderBuilder::cuboid(w / 2.0, h / 2.0)
                .translation(Vector::new(x + w / 2.0, y + h / 2.0)),
            Shape::Disc { x, y, r } => ColliderBuilder::ball(r).translation(Vector::new(x, y)),
            Shape::Segment { x1, y1, x2, y2 } => {
                ColliderBuilder::segment(Vector::new(x1, y1), Vector::new(x2, y2))
            }
        };
        w.insert_collider(c, Some(ground));
    }
    let solids = w
        .colliders
        .iter()
        .map(|(_, c)| {
            let b = c.compute_aabb();
            StaticSolid {
                bounds: [b.mins.x, b.mins.y, b.maxs.x, b.maxs.y],
                pose: *c.position(),
                shape: c.shared_shape().clone(),
            }
        })
        .collect();
    (w, solids)
}

/// The robot's rigid body and collider: a disc of `radius` and `mass` on frictionless
/// wheels, never asleep, with continuous collision detection.
fn robot_body(radius: f32, mass: f32) -> (RigidBodyBuilder, ColliderBuilder) {
    let area = std::f32::consts::PI * radius * radius;
    (
        RigidBodyBuilder::dynamic()
            .can_sleep(false)
            .ccd_enabled(true),
        ColliderBuilder::ball(radius)
            .density(mass / area)
            .friction(0.0),
    )
}

/// A team's robots as rapier2d bodies in one physics world with the static solids: each
/// member's velocities are targets each control step, one physics step moves them all
/// together, and contacts (with a wall or another robot) are collisions. Every step goes
/// through rapier's pipeline.
pub struct DynamicTeam {
    world: PhysicsWorld,
    robots: Vec<(RigidBodyHandle, ColliderHandle)>,
    solids: Vec<StaticSolid>,
    radius: f32,
    angles: [f32; 8],
    /// Each member's position before the last step.
    before: Vec<[f32; 2]>,
}

impl DynamicTeam {
    /// The physics world of `world` with one robot of `radius` and `mass` at each of
    /// `starts`, stepping `dt`.
    pub fn new(world: &World, starts: &[Pose], (radius, mass, dt): (f32, f32, f32)) -> Self {
        let (mut w, solids) = physics_world(world, dt);
        let robots = (starts.iter())
            .map(|s| {
                let (body, collider) = robot_body(radius, mass);
                let at = Pose2::new(Vector::new(s.x, s.y), s.theta);
                w.insert(body.pose(at), collider)
            })
            .collect();
        DynamicTeam {
            world: w,
            robots,
            solids,
            radius,
            angles: SENSOR_ANGLES,
            before: starts.iter().map(|s| [s.x, s.y]).collect(),
        }
    }

    /// The same team, its sensors looking at `angles` (rad from the heading).
    pub fn with_sensors(mut self, angles: [f32; 8]) -> Self {
        self.angles = angles;
        self
    }

    /// Member `i`'s pose.
    pub fn pose(&self, i: usize) -> Pose {
        let p = self.world.bodies[self.robots[i].0].position();
        Pose {
            x: p.translation.x,
            y: p.translation.y,
            theta: wrap(p.rotation.angle()),
        }
    }

    /// Member `i`'s 8 readings within `range`: rays from its rim to the nearest solid or
    /// other robot.
    pub fn sense(&self, i: usize, range: f32, out: &mut [f32; 8]) {
        let Pose { x, y, theta } = self.pose(i);
        let others: Vec<Pose> = (0..self.robots.len())
            .filter(|&j| j != i)
            .map(|j| self.pose(j))
            .collect();
        let ball = Ball::new(self.radius);
        for (o, a) in out.iter_mut().zip(self.angles) {
            let (s, c) = (theta + a).sin_cos();
            let ray = Ray::new(
                Vector::new(x + self.radius * c, y + self.radius * s),
                Vector::new(c, s),
            );
            let mut best = range;
            for solid in &self.solids {
                if let Some(t) = solid.shape.cast_ray(&solid.pose, &ray, best, true) {
                    best = best.min(t);
                }
            }
            for p in &others {
                let at = Pose2::new(Vector::new(p.x, p.y), 0.0);
                if let Some(t) = ball.cast_ray(&at, &ray, best, true) {
                    best = best.min(t);
                }
            }
            *o = best;
        }
    }

    /// Member `i`'s command for the next step: speed `v`, turn rate `omega`, and an instant
    /// turn of the heading by `turn` (as the kinematic model's actions turn).
    pub fn command(&mut self, i: usize, v: f32, omega: f32, turn: f32) {
        let rb = &mut self.world.bodies[self.robots[i].0];
        let p = *rb.position();
        let theta = p.rotation.angle() + turn;
        if turn != 0.0 {
            rb.set_position(Pose2::new(p.translation, theta), true);
        }
        let heading = theta + omega * self.world.integration_parameters.dt;
        rb.set_linvel(Vector::new(v * heading.cos(), v * heading.sin()), true);
        rb.set_angvel(omega, true);
    }

    /// One physics step of every member.
    pub fn step(&mut self) {
        self.before = (0..self.robots.len())
            .map(|i| {
                let p = self.pose(i);
                [p.x, p.y]
            })
            .collect();
        self.world.step();
    }

    /// How member `i` moved in the last step: the distance, and whether it is in contact
    /// with a wall or another robot.
    pub fn advance_of(&self, i: usize) -> Advance {
        let now = self.pose(i);
        let b = self.before[i];
        let collided = (self.world.narrow_phase)
            .contact_pairs_with(self.robots[i].1)
            .any(|p| p.has_any_active_contact());
        Advance {
            collided,
            moved: ((now.x - b[0]).powi(2) + (now.y - b[1]).powi(2)).sqrt(),
        }
    }
}

/// The least of squared distances, NaN if any is NaN (so that a NaN distance is never clear,
/// as `d2 > margin²` is false for it).
fn nearest_of(d2: impl IntoIterator<Item = f32>) -> f32 {
    d2.into_iter().fold(f32::INFINITY, |least, d| {
        if least.is_nan() || d >= least {
            least
        } else {
            d
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuous::builtin;
    use rand::{RngExt, SeedableRng};

    fn bits(p: Pose2) -> [u32; 4] {
        [
            p.translation.x.to_bits(),
            p.translation.y.to_bits(),
            p.rotation.re.to_bits(),
            p.rotation.im.to_bits(),
        ]
    }

    /// Random commands, with turns, from each start of `room` in turn on one body: the body
    /// whose clear steps are taken off the pipeline against the body that takes every step
    /// through it. Returns (clear steps, steps).
    fn compare(room: &str, steps: usize, seed: u64) -> (usize, usize) {
        let world = builtin(room).unwrap();
        let mut rng = gep_core::Prng::seed_from_u64(seed);
        let (mut clear, mut all) = (0, 0);
        let mut fast = DynamicBody::new(&world, 0.3, 50.0, 0.05);
        let mut slow = DynamicBody::new(&world, 0.3, 50.0, 0.05).pipeline_only();
        for &start in &world.starts {
            fast.reset(start);
            slow.reset(start);
            let (mut v, mut omega) = (0.0f32, 0.0f32);
            for step in 0..steps {
                if rng.random_bool(0.1) {
                    v = rng.random_range(-2.0..2.0);
                }
                if rng.random_bool(0.1) {
                    omega = if rng.random_bool(0.5) {
                        0.0
                    } else {
                        rng.random_range(-1.5..1.5)
                    };
                }
                let turn = if rng.random_bool(0.05) {
                    SENSOR_ANGLES[rng.random_range(1..8)]
                } else {
                    0.0
                };
                let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
                fast.sense(1.5, &mut a);
                slow.sense(1.5, &mut b);
                // before rapier's first step its query pipeline has no tree (nothing is hit)
                if slow.stepped {
                    assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits), "{room} {step}");
                }
                let p = fast.pose();
                clear += fast.clear(p.x, p.y, v, 0.05) as usize;
                all += 1;
                let (p, q) = (
                    fast.advance(v, omega, turn, 0.05),
                    slow.advance(v, omega, turn, 0.05),
                );
                assert_eq!(p, q, "{room} step {step}");
                assert_eq!(bits(fast.pose2()), bits(slow.pose2()), "{room} step {step}");
            }
        }
        (clear, all)
    }

    #[test]
    fn clear_steps_off_the_pipeline_give_rapiers_poses_bit_for_bit() {
        let rooms = ["test2", "test1", "train2", "wall2", "wall5", "forage"];
        for (k, room) in rooms.into_iter().enumerate() {
            for seed in 0..3 {
                let (clear, all) = compare(room, 2000, 10 * k as u64 + seed);
                // both kinds of step, and the switch between them, are exercised
                assert!(
                    clear > all / 5 && all - clear > 50,
                    "{room}: {clear} of {all} clear"
                );
            }
        }
    }

    #[test]
    fn team_members_see_and_meet_each_other_as_rapier_bodies() {
        let world = builtin("open12").unwrap();
        let r = 0.3;
        let starts = [
            Pose {
                x: 4.0,
                y: 6.0,
                theta: 0.0,
            },
            Pose {
                x: 6.0,
                y: 6.0,
                theta: std::f32::consts::PI,
            },
        ];
        let mut team = DynamicTeam::new(&world, &starts, (r, 50.0, 0.05));
        let mut rays = [0.0; 8];
        team.sense(0, 1.5, &mut rays);
        // the front ray leaves member 1's rim and meets member 2's: 2 m apart, 1.4 m between
        assert!((rays[0] - (2.0 - 2.0 * r)).abs() < 1e-4, "{rays:?}");
        assert_eq!(rays[4], 1.5, "nothing behind within range");
        let mut met = None;
        for step in 0..100 {
            team.command(0, 1.0, 0.0, 0.0);
            team.command(1, 1.0, 0.0, 0.0);
            team.step();
            let (a, b) = (team.pose(0), team.pose(1));
            assert!(b.x - a.x > 2.0 * r - 0.05, "step {step}: they pass through");
            if team.advance_of(0).collided && team.advance_of(1).collided {
                met = Some(step);
                break;
            }
        }
        // 1.4 m closed at 2 m/s: contact after about 14 steps of 0.05 s
        let met = met.expect("the robots meet");
        assert!((12..=16).contains(&met), "met at step {met}");
    }
}
