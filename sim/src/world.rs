//! The rapier2d world: the AUV as a dynamic rigid body with its hull collider, the
//! obstacles as colliders never smaller than their shapes ([`crate::obstacles`]), a fixed
//! step, and the contact bookkeeping.
//!
//! - An obstacle standing still is a fixed collider at its centre, with its rotation. A
//!   moving one is a collider on a kinematic, position-based rigid body: before every
//!   rapier step from `t` to `t + dt` the body's next position is set to
//!   [`Obstacle::center_at`]`(t + dt)` (the world's time, steps × step length, starting
//!   at 0), with the obstacle's rotation; rapier moves it there over the step with the
//!   velocity that implies, so the narrow phase, the contact events and the solver see it
//!   (it pushes the hull and is never pushed: its mass is infinite).
//! - No gravity (the horizontal plane); no friction or restitution on any collider
//!   (contact is a failure to detect, not a manoeuvre to model).
//! - Fixed rapier step `SimSettings::dt_s / SimSettings::substeps` (default 0.01 s; the
//!   plant step is limited to 1e-4 ..= 0.1 s: above 0.1 s the RK4 force target and rapier's
//!   45° rotation cap per step stop being harmless, below 1e-4 s it is only slow).
//! - rapier's collision events (`Started`/`Stopped`) between hull and obstacles are recorded
//!   as [`CollisionRecord`]s, stamped with the time at the start of the step whose
//!   narrow phase raised them; rapier raises them as soon as a *speculative* contact
//!   exists, i.e. when the hull is within `prediction_distance_m` of the obstacle.
//! - Contact pairs with active contacts are logged after every step as
//!   [`ContactPairRecord`]s (deepest point, normal).
//! - A touch ([`model::ContactEvent`]) is recorded when the exact parry2d distance between
//!   the hull collider and an obstacle collider falls to `touch_tol_m` or below; its time is
//!   interpolated linearly to the zero crossing of the distance within the step.

use std::sync::Mutex;

use model::{ContactEvent, Hull, Obstacle, VehicleParams};
use parry2d_f64::query;
use rapier2d_f64::prelude::*;

use crate::error::SimError;
use crate::hydro::{BodyState, Wrench};
use crate::obstacles::{HullShape, ObstaclePolygon, validate_obstacle};
use crate::settings::SimSettings;

/// A rapier collision event between the hull and an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionRecord {
    /// Time at the start of the step whose narrow phase raised the event, s.
    pub time_s: f64,
    /// Index of the obstacle in the scenario.
    pub obstacle: usize,
    /// `true` for `Started`, `false` for `Stopped`.
    pub started: bool,
}

/// An active hull–obstacle contact pair after one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPairRecord {
    /// Time at the end of the step, s.
    pub time_s: f64,
    /// Index of the obstacle in the scenario.
    pub obstacle: usize,
    /// Number of active contact points.
    pub n_points: usize,
    /// Signed distance of the deepest contact point (negative: penetration), m.
    pub deepest_dist_m: f64,
    /// Contact normal of the deepest point's manifold, world frame.
    pub normal: [f64; 2],
}

/// Collects rapier's collision events during a step.
#[derive(Default)]
struct EventCollector {
    events: Mutex<Vec<CollisionEvent>>,
}

impl EventHandler for EventCollector {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        if let Ok(mut ev) = self.events.lock() {
            ev.push(event);
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// `user_data` of the hull collider (obstacles carry their index).
const HULL_TAG: u128 = u128::MAX;

/// The rapier world with one AUV and its obstacles, standing or moving.
pub struct World {
    physics: PhysicsWorld,
    settings: SimSettings,
    hull: HullShape,
    body: RigidBodyHandle,
    hull_collider: ColliderHandle,
    obstacles: Vec<Obstacle>,
    obstacle_colliders: Vec<ColliderHandle>,
    /// The kinematic body of each moving obstacle (`None`: standing still, fixed collider).
    obstacle_bodies: Vec<Option<RigidBodyHandle>>,
    polygons: Vec<Option<ObstaclePolygon>>,
    collector: EventCollector,
    n_steps: u64,
    collision_events: Vec<CollisionRecord>,
    contact_log: Vec<ContactPairRecord>,
    touches: Vec<ContactEvent>,
    touching: Vec<bool>,
    last_dist_m: Vec<Option<f64>>,
}

impl World {
    /// A world with the vehicle (`params` sets the body's mass `m` and inertia `I_z`) at
    /// `start` and the given obstacles.
    ///
    /// # Errors
    /// [`SimError::InvalidSettings`] for bad settings, [`SimError::InvalidObstacle`] for a
    /// non-finite, non-positive or otherwise invalid obstacle ([`crate::obstacles::validate_obstacle`]),
    /// [`SimError::NonFinite`] for a non-finite start.
    pub fn new(
        params: &VehicleParams,
        hull: &Hull,
        obstacles: &[Obstacle],
        start: &BodyState,
        settings: SimSettings,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        if !start.is_finite() {
            return Err(SimError::NonFinite {
                body: "auv",
                step: 0,
            });
        }
        if !(params.m.is_finite() && params.m > 0.0 && params.iz.is_finite() && params.iz > 0.0) {
            return Err(SimError::InvalidSettings {
                field: "vehicle",
                reason: format!(
                    "mass and inertia must be finite and > 0, got m = {}, Iz = {}",
                    params.m, params.iz
                ),
            });
        }
        let hs = HullShape::from_hull(hull);
        if !(hs.half_segment_m.is_finite()
            && hs.radius_m.is_finite()
            && hs.half_segment_m >= 0.0
            && hs.radius_m >= 0.0)
        {
            return Err(SimError::InvalidSettings {
                field: "hull",
                reason: format!("length and width must be finite and >= 0, got {hull:?}"),
            });
        }
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = settings.rapier_dt_s();
        physics.integration_parameters.num_solver_iterations = settings.solver_iterations;
        physics.integration_parameters.length_unit = 1.0;
        physics
            .integration_parameters
            .normalized_prediction_distance = settings.prediction_distance_m;

        let rb = RigidBodyBuilder::dynamic()
            .translation(Vector::new(start.x_m, start.y_m))
            .rotation(start.psi_rad)
            .linvel(Vector::new(start.vx_mps, start.vy_mps))
            .angvel(start.r_radps)
            .can_sleep(false)
            .additional_mass_properties(MassProperties::new(Vector::ZERO, params.m, params.iz))
            .build();
        let body = physics.bodies.insert(rb);
        let hull_builder = if hs.half_segment_m > 0.0 {
            ColliderBuilder::capsule_x(hs.half_segment_m, hs.radius_m)
        } else {
            ColliderBuilder::ball(hs.radius_m)
        };
        let hull_collider = physics.colliders.insert_with_parent(
            hull_builder
                .density(0.0)
                .friction(0.0)
                .restitution(0.0)
                .user_data(HULL_TAG)
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .build(),
            body,
            &mut physics.bodies,
        );

        let mut obstacle_colliders = Vec::with_capacity(obstacles.len());
        let mut obstacle_bodies = Vec::with_capacity(obstacles.len());
        let mut polygons = Vec::with_capacity(obstacles.len());
        for (index, o) in obstacles.iter().enumerate() {
            validate_obstacle(index, o)?;
            let shape = o.shape();
            let (builder, poly) = if shape.is_circle() {
                (ColliderBuilder::ball(o.radii[0].max(o.radii[1])), None)
            } else {
                let poly = ObstaclePolygon::circumscribing(&shape, settings.ellipse_vertices);
                let pts: Vec<Vector> = poly
                    .vertices_m
                    .iter()
                    .map(|v| Vector::new(v[0], v[1]))
                    .collect();
                // unmodified: parry's `from_convex_polyline` drops nearly collinear vertices,
                // which would cut corners off the circumscribed polygon
                let cp = ConvexPolygon::from_convex_polyline_unmodified(pts).ok_or_else(|| {
                    SimError::InvalidObstacle {
                        index,
                        reason: "could not build the circumscribing polygon".into(),
                    }
                })?;
                (ColliderBuilder::new(SharedShape::new(cp)), Some(poly))
            };
            let builder = builder
                .friction(0.0)
                .restitution(0.0)
                .user_data(index as u128);
            let (h, body) = if o.is_moving() {
                let rb = RigidBodyBuilder::kinematic_position_based()
                    .translation(Vector::new(shape.center[0], shape.center[1]))
                    .rotation(shape.rotation_rad)
                    .can_sleep(false)
                    .build();
                let bh = physics.bodies.insert(rb);
                let h =
                    physics
                        .colliders
                        .insert_with_parent(builder.build(), bh, &mut physics.bodies);
                (h, Some(bh))
            } else {
                let h = physics.colliders.insert(
                    builder
                        .translation(Vector::new(shape.center[0], shape.center[1]))
                        .rotation(shape.rotation_rad)
                        .build(),
                );
                (h, None)
            };
            obstacle_colliders.push(h);
            obstacle_bodies.push(body);
            polygons.push(poly);
        }
        let n = obstacles.len();
        Ok(Self {
            physics,
            settings,
            hull: hs,
            body,
            hull_collider,
            obstacles: obstacles.to_vec(),
            obstacle_colliders,
            obstacle_bodies,
            polygons,
            collector: EventCollector::default(),
            n_steps: 0,
            collision_events: Vec::new(),
            contact_log: Vec::new(),
            touches: Vec::new(),
            touching: vec![false; n],
            last_dist_m: vec![None; n],
        })
    }

    /// The settings in force.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// The hull capsule.
    pub fn hull(&self) -> &HullShape {
        &self.hull
    }

    /// The obstacles as given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The polygon standing in for obstacle `index` (`None` for a circle, simulated exactly),
    /// in the obstacle's own frame.
    pub fn obstacle_polygon(&self, index: usize) -> Option<&ObstaclePolygon> {
        self.polygons.get(index).and_then(|p| p.as_ref())
    }

    /// Where obstacle `index`'s collider is now: centre `[x_m, y_m]` and rotation, rad.
    /// `None` for an unknown index.
    pub fn obstacle_pose(&self, index: usize) -> Option<([f64; 2], f64)> {
        let c = self
            .physics
            .colliders
            .get(*self.obstacle_colliders.get(index)?)?;
        let t = c.translation();
        Some(([t.x, t.y], c.rotation().angle()))
    }

    /// rapier step length, s.
    pub fn dt_s(&self) -> f64 {
        self.physics.integration_parameters.dt
    }

    /// rapier steps taken.
    pub fn n_steps(&self) -> u64 {
        self.n_steps
    }

    /// Simulated time, s (steps × step length, so it never drifts).
    pub fn time_s(&self) -> f64 {
        self.n_steps as f64 * self.dt_s()
    }

    /// The body's state.
    pub fn body_state(&self) -> BodyState {
        let rb = &self.physics.bodies[self.body];
        let p = rb.translation();
        let v = rb.linvel();
        BodyState {
            x_m: p.x,
            y_m: p.y,
            psi_rad: rb.rotation().angle(),
            vx_mps: v.x,
            vy_mps: v.y,
            r_radps: rb.angvel(),
        }
    }

    /// rapier collision events recorded so far.
    pub fn collision_events(&self) -> &[CollisionRecord] {
        &self.collision_events
    }

    /// Active contact pairs logged so far, one record per pair and step.
    pub fn contact_log(&self) -> &[ContactPairRecord] {
        &self.contact_log
    }

    /// Touches (distance ≤ `touch_tol_m`) recorded so far, in time order.
    pub fn touches(&self) -> &[ContactEvent] {
        &self.touches
    }

    /// Exact parry2d distance between the hull collider and obstacle collider `index`
    /// (0 when they overlap), m. `None` for an unknown index.
    pub fn collider_distance_m(&self, index: usize) -> Option<f64> {
        let h = *self.obstacle_colliders.get(index)?;
        let c1 = &self.physics.colliders[self.hull_collider];
        let c2 = &self.physics.colliders[h];
        query::distance(c1.position(), c1.shape(), c2.position(), c2.shape())
            .ok()
            .map(|d| d.distance)
    }

    /// Advances one rapier step with `wrench` applied over it.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] if the wrench or the resulting state is not finite.
    pub fn step(&mut self, wrench: &Wrench) -> Result<(), SimError> {
        let step = self.n_steps;
        if !(wrench.force_n.iter().all(|f| f.is_finite()) && wrench.torque_nm.is_finite()) {
            return Err(SimError::NonFinite { body: "auv", step });
        }
        let t0 = self.time_s();
        let t1 = (self.n_steps + 1) as f64 * self.dt_s();
        for (o, body) in self.obstacles.iter().zip(&self.obstacle_bodies) {
            if let Some(bh) = body
                && let Some(rb) = self.physics.bodies.get_mut(*bh)
            {
                let c = o.center_at(t1);
                rb.set_next_kinematic_translation(Vector::new(c[0], c[1]));
            }
        }
        {
            let rb = &mut self.physics.bodies[self.body];
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(Vector::new(wrench.force_n[0], wrench.force_n[1]), true);
            rb.add_torque(wrench.torque_nm, true);
        }
        self.physics.step_with_events(&(), &self.collector);
        self.n_steps += 1;
        if !self.body_state().is_finite() {
            return Err(SimError::NonFinite { body: "auv", step });
        }
        self.record_contacts(t0);
        Ok(())
    }

    fn obstacle_of(&self, a: ColliderHandle, b: ColliderHandle) -> Option<usize> {
        let other = if a == self.hull_collider {
            b
        } else if b == self.hull_collider {
            a
        } else {
            return None;
        };
        let tag = self.physics.colliders.get(other)?.user_data;
        usize::try_from(tag)
            .ok()
            .filter(|&i| i < self.obstacles.len())
    }

    fn record_contacts(&mut self, t0: f64) {
        let t1 = self.time_s();
        let events: Vec<CollisionEvent> = match self.collector.events.lock() {
            Ok(mut ev) => std::mem::take(&mut *ev),
            Err(_) => Vec::new(),
        };
        for ev in events {
            if let Some(obstacle) = self.obstacle_of(ev.collider1(), ev.collider2()) {
                self.collision_events.push(CollisionRecord {
                    time_s: t0,
                    obstacle,
                    started: ev.started(),
                });
            }
        }
        // candidate obstacles: every pair the narrow phase tracks for the hull
        let mut candidates: Vec<usize> = Vec::new();
        for pair in self
            .physics
            .narrow_phase
            .contact_pairs_with(self.hull_collider)
        {
            let Some(obstacle) = self.obstacle_of(pair.collider1, pair.collider2) else {
                continue;
            };
            candidates.push(obstacle);
            if pair.has_any_active_contact() {
                let n_points: usize = pair
                    .solver_manifolds()
                    .iter()
                    .map(|m| m.data.solver_contacts.len())
                    .sum();
                let (deepest_dist_m, normal) = match pair.find_deepest_contact() {
                    Some((m, c)) => (c.dist, [m.data.normal.x, m.data.normal.y]),
                    None => (f64::INFINITY, [0.0, 0.0]),
                };
                self.contact_log.push(ContactPairRecord {
                    time_s: t1,
                    obstacle,
                    n_points,
                    deepest_dist_m,
                    normal,
                });
            }
        }
        candidates.sort_unstable();
        candidates.dedup();
        let tol = self.settings.touch_tol_m;
        let mut seen = vec![false; self.obstacles.len()];
        for &i in &candidates {
            seen[i] = true;
            let Some(d) = self.collider_distance_m(i) else {
                continue;
            };
            if d <= tol && !self.touching[i] {
                let frac = match self.last_dist_m[i] {
                    Some(dp) if dp > d => (dp / (dp - d)).clamp(0.0, 1.0),
                    _ => 1.0,
                };
                self.touches.push(ContactEvent {
                    time_s: t0 + frac * (t1 - t0),
                    obstacle: i,
                });
                self.touching[i] = true;
            } else if d > 2.0 * tol + 1e-9 {
                self.touching[i] = false;
            }
            self.last_dist_m[i] = Some(d);
        }
        for (i, s) in seen.iter().enumerate() {
            if !s {
                self.touching[i] = false;
                self.last_dist_m[i] = None;
            }
        }
    }
}
