//! The dynamic mode: the robot as a 50 kg rapier2d rigid body whose velocities are targets
//! each step, contacts resolved by rapier's full pipeline, sensors cast through its query
//! pipeline.

use rapier2d::prelude::*;

use super::robot::{Advance, Body, SENSOR_ANGLES, wrap};
use super::world::{Pose, Shape, World};

/// A rapier2d world holding the static solids and the robot body.
pub struct DynamicBody {
    world: PhysicsWorld,
    robot: RigidBodyHandle,
    collider: ColliderHandle,
    radius: f32,
}

impl DynamicBody {
    /// Builds the physics world of `world` with a robot of `radius` and `mass`.
    pub fn new(world: &World, radius: f32, mass: f32, dt: f32) -> Self {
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
        let area = std::f32::consts::PI * radius * radius;
        let (robot, collider) = w.insert(
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                .ccd_enabled(true),
            ColliderBuilder::ball(radius)
                .density(mass / area)
                .friction(0.0),
        );
        DynamicBody {
            world: w,
            robot,
            collider,
            radius,
        }
    }

    fn touching(&self) -> bool {
        self.world
            .narrow_phase
            .contact_pairs_with(self.collider)
            .any(|p| p.has_any_active_contact())
    }
}

impl Body for DynamicBody {
    fn reset(&mut self, pose: Pose) {
        let rb = &mut self.world.bodies[self.robot];
        rb.set_position(Pose2::new(Vector::new(pose.x, pose.y), pose.theta), true);
        rb.set_linvel(Vector::ZERO, true);
        rb.set_angvel(0.0, true);
    }

    fn pose(&self) -> Pose {
        let p = self.world.bodies[self.robot].position();
        Pose {
            x: p.translation.x,
            y: p.translation.y,
            theta: wrap(p.rotation.angle()),
        }
    }

    fn sense(&mut self, range: f32, out: &mut [f32; 8]) {
        let Pose { x, y, theta } = self.pose();
        let qp = self
            .world
            .query_pipeline_with_filter(QueryFilter::default().exclude_rigid_body(self.robot));
        for (o, a) in out.iter_mut().zip(SENSOR_ANGLES) {
            let (s, c) = (theta + a).sin_cos();
            let ray = Ray::new(
                Vector::new(x + self.radius * c, y + self.radius * s),
                Vector::new(c, s),
            );
            *o = qp
                .cast_ray(&ray, range, true)
                .map_or(range, |(_, t)| t.min(range));
        }
    }

    fn advance(&mut self, v: f32, omega: f32, turn: f32, dt: f32) -> Advance {
        let before = self.pose();
        let rb = &mut self.world.bodies[self.robot];
        if turn != 0.0 {
            // an action turns the heading at once, as in the kinematic model
            let p = Vector::new(before.x, before.y);
            rb.set_position(Pose2::new(p, before.theta + turn), true);
        }
        let heading = before.theta + turn + omega * dt;
        rb.set_linvel(Vector::new(v * heading.cos(), v * heading.sin()), true);
        rb.set_angvel(omega, true);
        self.world.step();
        let after = self.pose();
        let moved = ((after.x - before.x).powi(2) + (after.y - before.y).powi(2)).sqrt();
        Advance {
            collided: self.touching(),
            moved,
        }
    }
}
