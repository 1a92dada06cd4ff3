//! One rapier world per simulation: a static ground whose top is y = 0 and the scaled object
//! standing on it, with the footprint as its own native collider.
//!
//! Contact representation and friction model, chosen by measuring them against the analytic
//! oracles (`tests/oracles.rs`, `examples/contact_study.rs`):
//! - The footprint is a collider of its own: a native cuboid (rectangular footprints) or a native
//!   cylinder (round ones; for a round footprint scaled to an ellipse, of the mean semi-axis), or
//!   the polygon itself (≤ 4 corners). A box or plain cylinder is that collider at full height.
//!   The rest of the shape is the convex hull of the part of the mesh more than `LIFT` above the
//!   bottom, so it never touches the ground while the object is upright. (A convex hull of a
//!   round flat bottom would rest on the first 4 vertices of its face: a lopsided support that
//!   drifts and tips. A 4-corner prism on the ends of an ellipse's axes spun down 0.8–1.35× the
//!   rim law and drifted up to 0.9 m; the mean-radius cylinder stays within 3 % and 0.5 mm.)
//! - Friction (default `FrictionKind::Points`) is Coulomb's law at fixed points of the true
//!   footprint (its corners, or 8 points on its rim, by default moved in to `DEFAULT_INSET` of
//!   their distance from its centre; the laws below are for the exact points), solved exactly by
//!   `friction.rs`, while
//!   rapier, with frictionless contacts, handles gravity, the normal contact and tipping. Measured
//!   at μ = 0.07: a pure slide stops at v0²/(2μg) − v0·dt/2 for every shape; spin-down follows the
//!   rim/corner law α = μ m g r / I within 1.5 % (3 % for ellipses); sliding and spinning stop
//!   within 0–2 steps of each other for round footprints and 3–12 steps for boxes, whose corner
//!   contacts let the spin die just before the slide, as the 4-point Coulomb model predicts.
//!   rapier's own models fail one oracle each: `Coulomb` couples slide and spin but its friction
//!   is skewed from the slip at off-axis contacts (a cube slides 6.7 % too far, cylinders and
//!   cups 0.8–1.9 %), and `Simplified` brakes a slide exactly but treats twist apart from it (the
//!   spin of a pushed box stops 1.4 s before its slide, which ends 16 % short). Both remain
//!   available (`friction_model`).
//! - Ground contacts are forced to push straight up (`FlatGround`), and continuous collision
//!   detection is off.
//! - Mass properties are those of the real solid (from its second moments), attached as
//!   additional mass properties; every collider has density 0.

use rapier3d::math::Matrix;
use rapier3d::prelude::{
    ActiveHooks, ColliderBuilder, ContactModificationContext, FrictionModel, PhysicsHooks, PhysicsWorld, Pose, RigidBodyBuilder,
    RigidBodyHandle, Rotation, SharedShape, Vector,
};

use crate::footprint::FootShape;
use crate::friction::{Kinematics, PointFriction};
use crate::geometry::P3;
use crate::object::ScaledObject;

/// Physics step (s): the original ran Bullet at 60 Hz.
pub const DT: f64 = 1.0 / 60.0;
/// Gravity (m/s²), along −y.
pub const GRAVITY: f64 = 9.81;
/// Thickness of a footprint slab (m).
pub const SLAB: f64 = 0.02;
/// Height above the bottom (m) below which only the footprint collider exists: enough beyond
/// rapier's prediction distance (0.02 m) and its broad-phase margins that the rest of the shape
/// makes no contact pair with the ground while the object is upright.
pub const LIFT: f64 = 0.05;
/// Half extents of the ground box (m): far beyond any trajectory.
const GROUND_HALF: [f32; 3] = [200.0, 0.5, 200.0];

/// Who computes friction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionKind {
    /// Exact Coulomb friction at the footprint's points (`friction.rs`); rapier's contacts are
    /// frictionless.
    Points,
    /// rapier's solver, with the given friction model.
    Rapier(FrictionModel),
}

/// Fraction of their distance from the footprint's centre at which the friction points sit by
/// default. Bullet's box contacts brake a spin less than friction at the exact corners does;
/// points at this fraction reproduce the spin of the original cube data (docs/contact.md).
pub const DEFAULT_INSET: f64 = 0.9;

/// Settings of the physics, shared by all simulations of a dataset.
#[derive(Debug, Clone, Copy)]
pub struct PhysicsConfig {
    /// Coulomb friction coefficient between object and ground.
    pub friction: f64,
    pub kind: FrictionKind,
    /// With `FrictionKind::Points`: the friction points' distance from the footprint's centre as a
    /// fraction of the exact corners' (or rim points') distance; 1 puts them at the exact corners.
    pub inset: f64,
}

impl PhysicsConfig {
    /// The stage's default: Coulomb friction at points inset by `DEFAULT_INSET`.
    pub fn new(friction: f64) -> Self {
        PhysicsConfig { friction, kind: FrictionKind::Points, inset: DEFAULT_INSET }
    }

    /// Coulomb friction at the footprint's exact corners / rim points, the placement the analytic
    /// corner and rim laws describe.
    pub fn exact_corners(friction: f64) -> Self {
        PhysicsConfig { inset: 1.0, ..PhysicsConfig::new(friction) }
    }
}

/// Position, orientation and velocities of the body (world frame, centre of mass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    pub pos: [f64; 3],
    /// Quaternion (x, y, z, w).
    pub quat: [f64; 4],
    pub linvel: [f64; 3],
    pub angvel: [f64; 3],
}

impl BodyState {
    /// Yaw about +y of the body's x axis, in (−π, π].
    pub fn yaw(&self) -> f64 {
        let [x, y, z, w] = self.quat;
        // The body's x axis is (1 − 2(y² + z²), 2(xy + wz), 2(xz − wy)); a rotation by θ about +y
        // takes x̂ to (cos θ, 0, −sin θ).
        (-(2.0 * (x * z - w * y))).atan2(1.0 - 2.0 * (y * y + z * z))
    }

    /// Angle (rad) between the body's up axis and the world's.
    pub fn tilt(&self) -> f64 {
        let [x, _, z, _] = self.quat;
        (1.0 - 2.0 * (x * x + z * z)).clamp(-1.0, 1.0).acos()
    }

    pub fn speed(&self) -> f64 {
        norm(self.linvel)
    }

    pub fn spin(&self) -> f64 {
        norm(self.angvel)
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn v3(p: P3) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// A world with the ground and one object.
pub struct Scene {
    pub world: PhysicsWorld,
    pub body: RigidBodyHandle,
    /// Physics steps taken.
    pub steps: u64,
    friction: Option<PointFriction>,
    /// Normal impulse the ground gave the body during the last step (N·s).
    normal_impulse: f64,
}

impl Scene {
    /// The object upright at the origin (footprint bottom at y = 0, centre of mass above x = z = 0),
    /// at rest.
    pub fn new(obj: &ScaledObject, density: f64, cfg: &PhysicsConfig) -> Scene {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -GRAVITY as f32, 0.0);
        world.integration_parameters.dt = DT as f32;
        // No continuous collision detection (the original used none): objects only slide on a
        // thick ground, yet small ones moving their own size per step would trigger rapier's
        // automatic CCD, which costs more than the step itself.
        world.integration_parameters.max_ccd_substeps = 0;
        if let FrictionKind::Rapier(model) = cfg.kind {
            world.integration_parameters.friction_model = model;
        }
        // With friction of our own, rapier's contacts are frictionless.
        let mu = if cfg.kind == FrictionKind::Points { 0.0 } else { cfg.friction as f32 };

        let ground = world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(0.0, -GROUND_HALF[1], 0.0)));
        world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(GROUND_HALF[0], GROUND_HALF[1], GROUND_HALF[2])
                .friction(mu)
                .restitution(0.0)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS),
            ground,
            &mut world.bodies,
        );

        let mass = obj.mass.mass(density);
        let i = obj.mass.inertia(density);
        let inertia = Matrix::from_cols(
            Vector::new(i[0][0] as f32, i[1][0] as f32, i[2][0] as f32),
            Vector::new(i[0][1] as f32, i[1][1] as f32, i[2][1] as f32),
            Vector::new(i[0][2] as f32, i[1][2] as f32, i[2][2] as f32),
        );
        let mprops = rapier3d::prelude::MassProperties::with_inertia_matrix(Vector::ZERO, mass as f32, inertia);
        let body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, -obj.min_y as f32, 0.0))
                .additional_mass_properties(mprops)
                .can_sleep(false),
        );
        for c in colliders(obj) {
            world.colliders.insert_with_parent(c.friction(mu).restitution(0.0).density(0.0), body, &mut world.bodies);
        }
        let friction =
            (cfg.kind == FrictionKind::Points).then(|| PointFriction::new(cfg.friction, friction_points(obj, cfg.inset), mass, i));
        let normal_impulse = mass * GRAVITY * DT;
        let mut scene = Scene { world, body, steps: 0, friction, normal_impulse };
        // Mass properties are otherwise only computed during the first step, and the impulse
        // needs them.
        let Scene { world, body, .. } = &mut scene;
        world.bodies[*body].recompute_mass_properties_from_colliders(&world.colliders);
        scene
    }

    pub fn step(&mut self) {
        if let Some(f) = &mut self.friction {
            let b = &mut self.world.bodies[self.body];
            let (q, v, w) = (b.rotation(), b.linvel(), b.angvel());
            let k = Kinematics {
                quat: [q.x as f64, q.y as f64, q.z as f64, q.w as f64],
                linvel: [v.x as f64, v.y as f64, v.z as f64],
                angvel: [w.x as f64, w.y as f64, w.z as f64],
            };
            let (dv, dw) = f.solve(&k, self.normal_impulse);
            let lin = [k.linvel[0] + dv[0], k.linvel[1] + dv[1], k.linvel[2] + dv[2]];
            let ang = [k.angvel[0] + dw[0], k.angvel[1] + dw[1], k.angvel[2] + dw[2]];
            b.set_linvel(v3(lin), true);
            b.set_angvel(v3(ang), true);
        }
        let vy = self.world.bodies[self.body].linvel().y as f64;
        self.world.step_with_events(&FlatGround, &());
        self.steps += 1;
        if self.friction.is_some() {
            // Vertical momentum balance of the step gives the ground's normal impulse exactly
            // (friction is horizontal); rapier's per-contact reports double-count some manifolds.
            let b = &self.world.bodies[self.body];
            self.normal_impulse = (b.mass() as f64 * (b.linvel().y as f64 - vy + GRAVITY * DT)).max(0.0);
        }
    }

    pub fn state(&self) -> BodyState {
        let b = &self.world.bodies[self.body];
        let (p, q, v, w) = (b.translation(), b.rotation(), b.linvel(), b.angvel());
        BodyState {
            pos: [p.x as f64, p.y as f64, p.z as f64],
            quat: [q.x as f64, q.y as f64, q.z as f64, q.w as f64],
            linvel: [v.x as f64, v.y as f64, v.z as f64],
            angvel: [w.x as f64, w.y as f64, w.z as f64],
        }
    }

    /// Applies an impulse (N·s) at a world point.
    pub fn apply_impulse_at(&mut self, impulse: P3, point: P3) {
        self.world.bodies[self.body].apply_impulse_at_point(v3(impulse), v3(point), true);
    }

    /// Adds to the linear (m/s) and angular (rad/s) velocity.
    pub fn add_velocity(&mut self, dv: P3, dw: P3) {
        let b = &mut self.world.bodies[self.body];
        let (v, w) = (b.linvel(), b.angvel());
        b.set_linvel(v + v3(dv), true);
        b.set_angvel(w + v3(dw), true);
    }

    /// Gauss–Seidel sweeps of the friction solve so far (0 with rapier's friction).
    pub fn friction_sweeps(&self) -> u64 {
        self.friction.as_ref().map_or(0, |f| f.sweeps)
    }

    /// Normal impulse the ground gave the body during the last step (N·s), as the friction uses it.
    pub fn normal_impulse(&self) -> f64 {
        self.normal_impulse
    }

    /// Mass (kg) and world inertia about the vertical (kg·m²) as rapier sees them.
    pub fn mass_and_inertia_yy(&self) -> (f64, f64) {
        let b = &self.world.bodies[self.body];
        let mp = &b.mass_properties().local_mprops;
        let i = mp.reconstruct_inertia_matrix();
        (b.mass() as f64, i.y_axis.y as f64)
    }
}

/// Makes every contact with the ground push straight up. Contacts between two flat faces are
/// degenerate for GJK, and parry occasionally returns a normal tilted by 15–20° for a thin
/// cylinder lying flat on a box; such a contact kicks the object sideways and up. The ground's top
/// face is flat, so its contact normal is known exactly.
struct FlatGround;

impl PhysicsHooks for FlatGround {
    fn modify_solver_contacts(&self, ctx: &mut ContactModificationContext) {
        let Some(m) = ctx.rigid_mut() else { return };
        // The normal points from the first collider to the second: up if the ground is first.
        let n = Vector::new(0.0, if m.normal.y >= 0.0 { 1.0 } else { -1.0 }, 0.0);
        *m.normal = n;
        for c in m.solver_contacts.iter_mut() {
            c.dist = (c.anchor2 - c.anchor1).dot(n);
        }
    }
}

/// The object's colliders in its centre-of-mass frame (see the module documentation).
fn colliders(obj: &ScaledObject) -> Vec<ColliderBuilder> {
    let height = obj.max_y - obj.min_y;
    let full = obj.prism && matches!(&obj.foot, FootShape::Rect(_) | FootShape::Round { .. }) && !is_ellipse(&obj.foot);
    let t = if full { height } else { SLAB.min(height) };
    let yc = (obj.min_y + t / 2.0) as f32;
    let mut out = Vec::new();
    let foot = match &obj.foot {
        FootShape::Rect(r) => ColliderBuilder::cuboid(r.half[0] as f32, (t / 2.0) as f32, r.half[1] as f32).position(Pose::from_parts(
            Vector::new(r.center[0] as f32, yc, r.center[1] as f32),
            Rotation::from_rotation_y(-r.angle as f32),
        )),
        FootShape::Round { center, semi, angle } => {
            // rapier has no elliptic cylinder; the mean semi-axis keeps the rim law's lever.
            let radius = 0.5 * (semi[0] + semi[1]);
            ColliderBuilder::cylinder((t / 2.0) as f32, radius as f32)
                .position(Pose::from_parts(Vector::new(center[0] as f32, yc, center[1] as f32), Rotation::from_rotation_y(-*angle as f32)))
        }
        FootShape::Polygon(poly) => prism_of(poly, obj.min_y, obj.min_y + t),
    };
    out.push(foot);
    if !full {
        if let Some(hull) = obj.rest.and_then(|h| h.clone().scaled(v3(obj.scale))) {
            out.push(ColliderBuilder::new(SharedShape::new(hull)));
        }
    }
    out
}

/// Where friction acts (body frame, on the bottom): the corners of a rectangle or polygon, or 8
/// points evenly spread (in angle parameter) on the rim of an ellipse, each moved towards the
/// footprint's centre (the rectangle's or ellipse's centre, the polygon's vertex mean) to
/// `inset` × its distance from it.
pub fn friction_points(obj: &ScaledObject, inset: f64) -> Vec<P3> {
    let exact = exact_points(obj);
    let n = exact.len() as f64;
    let centre = match &obj.foot {
        FootShape::Rect(r) => r.center,
        FootShape::Round { center, .. } => *center,
        FootShape::Polygon(_) => [exact.iter().map(|p| p[0]).sum::<f64>() / n, exact.iter().map(|p| p[2]).sum::<f64>() / n],
    };
    exact.into_iter().map(|p| [centre[0] + inset * (p[0] - centre[0]), p[1], centre[1] + inset * (p[2] - centre[1])]).collect()
}

fn exact_points(obj: &ScaledObject) -> Vec<P3> {
    let y = obj.min_y;
    match &obj.foot {
        FootShape::Rect(r) => {
            let (c, s) = (r.angle.cos(), r.angle.sin());
            [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]]
                .iter()
                .map(|u| {
                    let (a, b) = (u[0] * r.half[0], u[1] * r.half[1]);
                    [r.center[0] + a * c - b * s, y, r.center[1] + a * s + b * c]
                })
                .collect()
        }
        FootShape::Round { center, semi, angle } => {
            let (c, s) = (angle.cos(), angle.sin());
            (0..ROUND_POINTS)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / ROUND_POINTS as f64;
                    let (a, b) = (semi[0] * t.cos(), semi[1] * t.sin());
                    [center[0] + a * c - b * s, y, center[1] + a * s + b * c]
                })
                .collect()
        }
        FootShape::Polygon(poly) => poly.iter().map(|p| [p[0], y, p[1]]).collect(),
    }
}

/// Friction points on a round rim.
const ROUND_POINTS: usize = 8;

fn is_ellipse(foot: &FootShape) -> bool {
    matches!(foot, FootShape::Round { semi, .. } if semi[0] != semi[1])
}

/// A vertical prism over a convex polygon (x, z) between heights y0 and y1.
fn prism_of(poly: &[[f64; 2]], y0: f64, y1: f64) -> ColliderBuilder {
    let pts: Vec<Vector> = poly.iter().flat_map(|p| [v3([p[0], y0, p[1]]), v3([p[0], y1, p[1]])]).collect();
    ColliderBuilder::convex_hull(&pts).expect("a prism over a non-degenerate polygon has a hull")
}
