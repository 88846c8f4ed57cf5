//! The rapier2d side of the world: bodies, colliders, stepping and queries.
//!
//! Choices, and why:
//! - **Robots are dynamic bodies driven by velocity.** Each tick the world
//!   sets every robot's linear velocity to its (limited) command and steps;
//!   the contact solver then removes whatever part of that velocity would
//!   push into a wall or another robot, so a robot driven into a wall stops
//!   at it and two robots driven head-on stop at each other, symmetrically
//!   (kinematic bodies would pass through each other and the walls, and a
//!   character controller would resolve robots one after another, favouring
//!   the first). Rotations are locked and friction and restitution are zero:
//!   a robot is a disc that slides along what it touches, and its heading is
//!   integrated by the world in f64 (for a disc it does not affect contact).
//! - **Speculative contacts cover a whole step.** The prediction distance is
//!   at least twice the farthest a robot can move in one dt, so contacts are
//!   found before bodies meet and nobody tunnels through a zero-thickness
//!   wall segment; CCD is also on for robots. Contacts are slightly soft: a
//!   robot that keeps pushing into a wall at speed u sits about
//!   0.005·u·dt inside it (measured: 34 µm at 0.2 m/s, 1.7 mm at 10 m/s,
//!   dt = 0.033 s), well inside the default 1 mm contact tolerance at
//!   robot speeds.
//! - **Contacts are reported at the end of the tick.** Rapier runs its
//!   narrow phase at the start of a step, so its manifolds describe the
//!   poses before the step. The world instead asks the query pipeline, after
//!   the step, for colliders within `contact_tolerance` of each robot (a
//!   ball of radius r + tolerance): contacts then match the poses published.
//! - **Static pieces are one segment collider each**, with no body, in the
//!   order of [`StaticGeometry::segments`]; `user_data` tags every collider
//!   with what it is (robot index or static index).
//! - **Determinism.** Single-threaded rapier (no `parallel` feature), bodies
//!   inserted in id order, contact recycling off, sleeping off: the same
//!   inputs give the same bits on the same build. (rapier's
//!   `enhanced-determinism` feature would extend this across platforms.)
//!
//! rapier2d 0.36 computes in f32 with glam vectors (`rapier2d::math::Vector`
//! is `glam::Vec2`, not nalgebra), so positions are converted at this
//! border and published poses carry f32 resolution (≈1e-7 m at 1 m).

use crate::config::WorldConfig;
use crate::statics::{Obstacle, StaticGeometry};
use mission_kit::Vec2;
use rapier2d::dynamics::{RigidBodyBuilder, RigidBodyHandle};
use rapier2d::geometry::{Ball, ColliderBuilder, ColliderHandle, Ray};
use rapier2d::math::{Pose as RPose, Vector as RVec};
use rapier2d::pipeline::{PhysicsWorld, QueryFilter};

const ROBOT_TAG: u128 = 1 << 64;
const STATIC_TAG: u128 = 2 << 64;
const INDEX_MASK: u128 = (1 << 64) - 1;

/// What a robot touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Touched {
    /// Another robot, by index.
    Robot(usize),
    Static(Obstacle),
}

pub(crate) struct Physics {
    world: PhysicsWorld,
    /// Body and collider of robot `i` (robots in id order).
    robots: Vec<(RigidBodyHandle, ColliderHandle)>,
    /// Owner of static collider `i` (its `user_data` index).
    obstacles: Vec<Obstacle>,
    /// The contact probe: a ball of radius r + contact tolerance.
    probe: Ball,
}

fn to_rapier(v: Vec2) -> RVec {
    RVec::new(v.x as f32, v.y as f32)
}

fn from_rapier(v: RVec) -> Vec2 {
    Vec2::new(v.x as f64, v.y as f64)
}

impl Physics {
    /// Builds the statics and one body per robot at `positions` (already
    /// validated: inside the arena, clear of walls and of each other).
    pub(crate) fn new(config: &WorldConfig, statics: &StaticGeometry, positions: &[Vec2]) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = RVec::ZERO;
        let params = &mut world.integration_parameters;
        params.dt = config.dt as f32;
        params.contact_recycling = false;
        let travel = config.max_speed() * config.dt;
        params.normalized_prediction_distance = params
            .normalized_prediction_distance
            .max((2.0 * travel) as f32);

        let mut obstacles = Vec::new();
        for (i, (owner, s)) in statics.segments().enumerate() {
            let collider = ColliderBuilder::segment(to_rapier(s.a), to_rapier(s.b))
                .friction(0.0)
                .restitution(0.0)
                .user_data(STATIC_TAG | i as u128);
            world.insert_collider(collider, None);
            obstacles.push(owner);
        }
        let radius = config.robot_radius as f32;
        let robots = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let body = RigidBodyBuilder::dynamic()
                    .translation(to_rapier(p))
                    .lock_rotations()
                    .can_sleep(false)
                    .ccd_enabled(true);
                let collider = ColliderBuilder::ball(radius)
                    .friction(0.0)
                    .restitution(0.0)
                    .user_data(ROBOT_TAG | i as u128);
                world.insert(body, collider)
            })
            .collect();
        let mut physics = Physics {
            world,
            robots,
            obstacles,
            probe: Ball::new((config.robot_radius + config.contact_tolerance) as f32),
        };
        physics.refresh();
        physics
    }

    /// A zero-length step: registers new colliders with the broad phase so
    /// that queries work before the first real step.
    pub(crate) fn refresh(&mut self) {
        let dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = 0.0;
        self.world.step();
        self.world.integration_parameters.dt = dt;
    }

    pub(crate) fn set_velocity(&mut self, robot: usize, velocity: Vec2) {
        let (body, _) = self.robots[robot];
        self.world.bodies[body].set_linvel(to_rapier(velocity), true);
    }

    /// Puts robot `robot` at `p`, at rest (a hand-over; call
    /// [`Physics::refresh`] after the last of them).
    pub(crate) fn set_position(&mut self, robot: usize, p: Vec2) {
        let (body, _) = self.robots[robot];
        let body = &mut self.world.bodies[body];
        body.set_translation(to_rapier(p), true);
        body.set_linvel(RVec::ZERO, true);
    }

    /// One physics step of the configured dt.
    pub(crate) fn step(&mut self) {
        self.world.step();
    }

    pub(crate) fn position(&self, robot: usize) -> Vec2 {
        let (body, _) = self.robots[robot];
        from_rapier(self.world.bodies[body].translation())
    }

    /// Whether no static collider cuts the segment from `a` to `b` (a ray
    /// cast against fixed colliders only, stopped at `b`).
    pub(crate) fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        if a == b {
            return true;
        }
        let ray = Ray::new(to_rapier(a), to_rapier(b - a));
        self.world
            .cast_ray(&ray, 1.0, true, QueryFilter::only_fixed())
            .is_none()
    }

    /// Everything within the contact tolerance of robot `robot` now.
    pub(crate) fn touching(&self, robot: usize) -> Vec<Touched> {
        let (_, collider) = self.robots[robot];
        let filter = QueryFilter::default().exclude_collider(collider);
        let pipeline = self.world.query_pipeline_with_filter(filter);
        let at = RPose::from_translation(to_rapier(self.position(robot)));
        let mut hits: Vec<Touched> = pipeline
            .intersect_shape(at, &self.probe)
            .filter_map(|(_, co)| {
                let index = (co.user_data & INDEX_MASK) as usize;
                match co.user_data & !INDEX_MASK {
                    ROBOT_TAG => Some(Touched::Robot(index)),
                    STATIC_TAG => self.obstacles.get(index).copied().map(Touched::Static),
                    _ => None,
                }
            })
            .collect();
        hits.sort();
        hits.dedup();
        hits
    }
}
