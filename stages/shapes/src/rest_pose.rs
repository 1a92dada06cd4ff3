//! The pose an imported mesh comes to rest in when it is lowered onto the plane in the file's
//! orientation: it tips, quasi-statically, over the edge or corner of its support nearest to the
//! vertical through its centre of mass until that vertical meets the support.
//!
//! Meshes come in arbitrary poses (a bunny on its ear, a cone on its tip), and the simulator
//! refuses an object that cannot stand. Each tip turns the object about a horizontal axis through
//! the support until its next vertex touches the plane, so the centre of mass falls, and the
//! object ends on a face of its convex hull. Lowered in several orientations, an object finds
//! several such faces: [`distinct_rest_poses`] keeps each once. The rotations are built from
//! square roots alone (no trigonometry), so the poses are the same to the bit on every machine.

use stage_api::geometry::{convex_hull, polygon_area_centroid, P2};
use stage_api::standing;

use crate::error::MeshProblem;
use crate::stability::{distance_inside, side_of_edge};
use crate::vec3::{self, Vec3};

/// Vertices within this fraction of the object's height of the lowest one touch the plane: a
/// margin for rounding (meshes are often stored in single precision), so each tip lands on a face
/// of the convex hull.
const CONTACT_TOL_REL: f64 = 1e-6;
/// Two poses rest on the same face when the body's downward directions differ by less than this
/// (about 0.6°).
const SAME_FACE: f64 = 0.01;
/// Every tip lowers the centre of mass onto another face of the convex hull, so the faces run out;
/// far fewer than this many tips are ever needed.
pub const MAX_TIPS: usize = 200;

/// A rotation about the centre of mass, row-major.
pub type Rotation = [[f64; 3]; 3];

pub const IDENTITY: Rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Where a mesh comes to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct RestPose {
    /// Turns the mesh (in its centre-of-mass frame) from the file's pose into the resting one.
    pub rotation: Rotation,
    /// How many times it tipped over (0: it stood as given).
    pub tips: usize,
}

/// A uniformly distributed rotation: a unit quaternion drawn by rejection from the 4-cube, which
/// needs no trigonometry.
pub fn random_rotation<R: rand::Rng>(rng: &mut R) -> Rotation {
    loop {
        let q: [f64; 4] = [0; 4].map(|_| 2.0 * rng.random::<f64>() - 1.0);
        let n2 = q.iter().map(|x| x * x).sum::<f64>();
        if n2 > 1e-6 && n2 <= 1.0 {
            let n = n2.sqrt();
            let [w, x, y, z] = q.map(|c| c / n);
            return [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ];
        }
    }
}

/// The body's own direction that points down in a pose: the face it rests on. Two poses that
/// rest on the same face differ only by a turn about the vertical.
fn down_in_body(r: &Rotation) -> Vec3 {
    [-r[1][0], -r[1][1], -r[1][2]]
}

/// The distinct poses a solid (centre of mass at the origin) comes to rest in when lowered in each
/// of `orientations`, in the order they are first found; two poses are the same when they rest
/// on the same face. Each pose's rotation takes the given vertices to it, and the vertices it
/// gives ([`posed`], as the shapes stage writes them) stand by the simulator's rule. An
/// orientation from which the solid finds no such pose adds none; it is an error only when none
/// does.
pub fn distinct_rest_poses(vertices: &[Vec3], orientations: &[Rotation]) -> Result<Vec<RestPose>, MeshProblem> {
    let mut poses: Vec<RestPose> = Vec::new();
    for start in orientations {
        let Some(pose) = settle_from(vertices, start)? else {
            continue;
        };
        let down = down_in_body(&pose.rotation);
        let same = |p: &RestPose| vec3::norm(vec3::sub(down_in_body(&p.rotation), down)) < SAME_FACE;
        if !poses.iter().any(same) {
            poses.push(pose);
        }
    }
    if poses.is_empty() {
        return Err(MeshProblem::NoRestingPose { tips: MAX_TIPS });
    }
    Ok(poses)
}

/// The vertices turned by `rotation`, exactly as a pose's object is written.
pub fn posed(vertices: &[Vec3], rotation: &Rotation) -> Vec<Vec3> {
    vertices.iter().map(|v| vec3::mat_vec(rotation, *v)).collect()
}

/// Settling a second time, from the final rotation applied to the original vertices, absorbs the
/// rounding between that product and the turned vertices the tipping ran on; a third is never
/// needed in practice.
const SETTLE_PASSES: usize = 3;

/// The resting pose reached from `start`, checked on the vertices it will be written with, or
/// `None` when the solid finds none from there.
fn settle_from(vertices: &[Vec3], start: &Rotation) -> Result<Option<RestPose>, MeshProblem> {
    let (mut rotation, mut tips) = (*start, 0);
    for _ in 0..SETTLE_PASSES {
        match settle(&posed(vertices, &rotation))? {
            // The rule accepted these very vertices.
            Settled::Rests(RestPose { tips: 0, .. }) => return Ok(Some(RestPose { rotation, tips })),
            Settled::Rests(pose) => {
                rotation = mat_mul(&pose.rotation, &rotation);
                tips += pose.tips;
            }
            Settled::Never => return Ok(None),
        }
    }
    Ok(None)
}

/// The resting pose of a solid whose centre of mass is the origin, from its vertices.
pub fn rest_pose(vertices: &[Vec3]) -> Result<RestPose, MeshProblem> {
    match settle(vertices)? {
        Settled::Rests(pose) => Ok(pose),
        Settled::Never => Err(MeshProblem::NoRestingPose { tips: MAX_TIPS }),
    }
}

/// How tipping ends.
enum Settled {
    Rests(RestPose),
    /// Every face it can reach is refused by the rule, or it has left [`MAX_TIPS`] faces.
    Never,
}

/// Tips the solid from face to face until the rule accepts one: where the centre of mass is beside
/// the contacts it falls toward it, where it is inside them but too near an edge it is pushed over
/// the nearest edge. When that way leads only to faces already left (two neighbouring faces that
/// each leave the centre of mass within the margin of their common edge, say), it is turned over
/// the face's other edges, the nearest first, as a hand setting it down would: depth first over
/// the faces of its convex hull, each once, at most [`MAX_TIPS`] of them. The first way on from
/// each face is the one gravity or the smallest push takes, so a solid that finds a face that way
/// rests where it always did.
fn settle(vertices: &[Vec3]) -> Result<Settled, MeshProblem> {
    let seen = |faces: &[Vec3], down: Vec3| faces.iter().any(|d| vec3::norm(vec3::sub(*d, down)) < SAME_FACE);
    // Faces it has stood on (the body's downward direction on each).
    let mut left: Vec<Vec3> = Vec::new();
    // Poses still to stand in, the next last: the rotation, the tips it took, and the turned
    // vertices when they were carried along the path (others are turned afresh when reached).
    let mut pending: Vec<(Rotation, usize, Option<Vec<Vec3>>)> = vec![(IDENTITY, 0, Some(vertices.to_vec()))];
    while let Some((rotation, tips, carried)) = pending.pop() {
        let current = carried.unwrap_or_else(|| posed(vertices, &rotation));
        let support = Support::of(&current)?;
        let Some(ways_on) = support.ways_on() else {
            return Ok(Settled::Rests(RestPose { rotation, tips }));
        };
        let down = down_in_body(&rotation);
        if seen(&left, down) {
            continue;
        }
        if left.len() > MAX_TIPS {
            break;
        }
        left.push(down);
        let mut next = Vec::new();
        for u in ways_on {
            let step = tip(&current, &support, u)?;
            let turned = mat_mul(&step, &rotation);
            if !seen(&left, down_in_body(&turned)) {
                next.push((step, turned));
            }
        }
        // The first way on carries the vertices turned by its own step, as a single path would.
        for (k, (step, turned)) in next.into_iter().enumerate().rev() {
            let carried = (k == 0).then(|| current.iter().map(|v| vec3::mat_vec(&step, *v)).collect());
            pending.push((turned, tips + 1, carried));
        }
    }
    Ok(Settled::Never)
}

/// The vertices on the plane, as the outline they make seen from above.
struct Support {
    /// The ground's height (the lowest vertex).
    ground: f64,
    /// Convex outline of the contact vertices, counter-clockwise in (x, z); one or two points for
    /// a corner or an edge.
    outline: Vec<P2>,
    /// The simulator accepts the pose (`stage_api::standing`): it stands, although its face may
    /// be a hair off the plane (a mesh's "flat" bottom rarely is).
    accepted: bool,
    /// Plan area of the whole object, for what counts as a point.
    plan_area: f64,
    tol: f64,
}

impl Support {
    fn of(vertices: &[Vec3]) -> Result<Support, MeshProblem> {
        let ground = vertices.iter().map(|v| v[1]).fold(f64::INFINITY, f64::min);
        let top = vertices.iter().map(|v| v[1]).fold(f64::NEG_INFINITY, f64::max);
        let height = top - ground;
        if !(height > 0.0) {
            return Err(MeshProblem::NoRestingPose { tips: 0 });
        }
        let near = |tol: f64| convex_hull(vertices.iter().filter(|v| v[1] <= ground + tol).map(|v| [v[0], v[2]]).collect(), 0.0);
        let tol = CONTACT_TOL_REL * height;
        let outline = near(tol);
        let plan = convex_hull(vertices.iter().map(|v| [v[0], v[2]]).collect(), 0.0);
        Ok(Support { ground, outline, accepted: standing::footing(vertices).is_ok(), plan_area: polygon_area(&plan), tol })
    }

    /// How far the vertical through the centre of mass (the origin) is inside an outline, and the
    /// nearest edge (negative: outside; −∞ for a point or an edge).
    fn inside(o: &[P2]) -> (f64, usize) {
        if o.len() >= 3 {
            distance_inside(o, [0.0, 0.0])
        } else {
            (f64::NEG_INFINITY, 0)
        }
    }

    /// The ways on from a refused pose, the one it takes by itself first (each the horizontal
    /// direction of a turn), or `None` if it stands by the simulator's rule
    /// (`stage_api::standing`), the one judge of that. Where the vertical through its centre of
    /// mass (the origin) misses the contacts it falls toward it, which lowers its centre of mass.
    /// Where it passes inside them but the rule refuses the pose (too near an edge for the rule's
    /// margin, or over a sliver of contacts), it is pushed over the nearest edge, as the smallest
    /// push would: the simulator would refuse it as it is. Then over the outline's other edges, the
    /// nearest first.
    fn ways_on(&self) -> Option<Vec<[f64; 2]>> {
        if self.accepted {
            return None;
        }
        let o = &self.outline;
        let mut edges: Vec<(f64, [f64; 2])> = if o.len() >= 2 {
            (0..o.len()).map(|k| (side_of_edge(o, k, [0.0, 0.0]), outward_normal(o[k], o[(k + 1) % o.len()]))).collect()
        } else {
            Vec::new()
        };
        // Stable, so edges equally near keep the outline's order (the nearest is the edge
        // `distance_inside` names) and the result is reproducible.
        edges.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pushes = edges.into_iter().map(|(_, u)| u);
        let (inside, _) = Support::inside(o);
        if inside > 0.0 {
            return Some(pushes.collect());
        }
        // Beside the contacts: toward the centre of mass, from their nearest point.
        let nearest = nearest_point(o);
        let d = [-nearest[0], -nearest[1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let falls = if len > 1e-9 * self.plan_area.sqrt() {
            [d[0] / len, d[1] / len]
        } else {
            // Balanced exactly over a corner or an edge: a fixed side, so the result is
            // reproducible.
            match o.len() {
                0 | 1 => [1.0, 0.0],
                _ => outward_normal(o[0], o[o.len() - 1]),
            }
        };
        Some(std::iter::once(falls).chain(pushes).collect())
    }
}

/// Turns the object toward `u` about the support's edge or corner furthest along `u` until its
/// next vertex touches the plane. In the pivot's frame a vertex at distance `s` along `u` and height `h` lands when
/// the turn reaches atan2(h, s), so the first to land has the largest s / h.
fn tip(vertices: &[Vec3], support: &Support, u: [f64; 2]) -> Result<Rotation, MeshProblem> {
    let pivot = furthest_along(&support.outline, u);
    let lands = vertices
        .iter()
        .filter(|v| v[1] - support.ground > support.tol)
        .map(|v| ((v[0] - pivot[0]) * u[0] + (v[2] - pivot[1]) * u[1], v[1] - support.ground))
        .max_by(|a, b| (a.0 * b.1).total_cmp(&(b.0 * a.1)))
        .ok_or(MeshProblem::NoRestingPose { tips: 0 })?;
    let (s, h) = lands;
    let len = (s * s + h * h).sqrt();
    Ok(turn_toward(u, s / len, h / len))
}

/// The rotation that takes the horizontal direction `u` down toward −y by the angle with cosine
/// `c` and sine `sn`: a point at `s·u + h·ŷ` goes to `(s c + h sn)·u + (h c − s sn)·ŷ`.
fn turn_toward(u: [f64; 2], c: f64, sn: f64) -> Rotation {
    let u3 = [u[0], 0.0, u[1]];
    let y = [0.0, 1.0, 0.0];
    let mut r = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] += (c - 1.0) * (u3[i] * u3[j] + y[i] * y[j]) + sn * (u3[i] * y[j] - y[i] * u3[j]);
        }
    }
    r
}

pub fn mat_mul(a: &Rotation, b: &Rotation) -> Rotation {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    m
}

/// `R S Rᵀ`: the second moments of a solid turned by `r`.
pub fn rotate_moments(r: &Rotation, s: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let rs = mat_mul(r, s);
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = rs[i][0] * r[j][0] + rs[i][1] * r[j][1] + rs[i][2] * r[j][2];
        }
    }
    m
}

/// The unit normal of the counter-clockwise edge a → b that points out of the polygon.
fn outward_normal(a: P2, b: P2) -> [f64; 2] {
    let e = [b[0] - a[0], b[1] - a[1]];
    let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
    [e[1] / len, -e[0] / len]
}

fn nearest_on_segment(a: P2, b: P2) -> P2 {
    let e = [b[0] - a[0], b[1] - a[1]];
    let ee = e[0] * e[0] + e[1] * e[1];
    let t = if ee > 0.0 { ((-a[0]) * e[0] + (-a[1]) * e[1]) / ee } else { 0.0 };
    let t = t.clamp(0.0, 1.0);
    [a[0] + t * e[0], a[1] + t * e[1]]
}

/// The point of the outline's boundary (a corner, an edge or a polygon) nearest to the origin.
fn nearest_point(o: &[P2]) -> P2 {
    let norm2 = |p: &P2| p[0] * p[0] + p[1] * p[1];
    match o.len() {
        0 => [0.0, 0.0],
        1 => o[0],
        2 => nearest_on_segment(o[0], o[1]),
        n => (0..n).map(|i| nearest_on_segment(o[i], o[(i + 1) % n])).min_by(|p, q| norm2(p).total_cmp(&norm2(q))).unwrap_or(o[0]),
    }
}

/// The pivot for a tip toward `u`: the outline's point furthest along `u` (every contact is then
/// behind the axis, so none sinks below the plane).
fn furthest_along(o: &[P2], u: [f64; 2]) -> P2 {
    o.iter().copied().max_by(|p, q| (p[0] * u[0] + p[1] * u[1]).total_cmp(&(q[0] * u[0] + q[1] * u[1]))).unwrap_or([0.0, 0.0])
}

/// The area of a convex outline (0 for a point or an edge).
fn polygon_area(o: &[P2]) -> f64 {
    if o.len() < 3 {
        return 0.0;
    }
    polygon_area_centroid(o).0.abs()
}

#[cfg(test)]
mod tests;
