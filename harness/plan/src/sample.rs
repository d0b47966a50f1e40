//! Sampling candidates from a scenario's `[plan]` table: points and inward
//! normals on the object's surface through parry.
//!
//! - A box face (`face = "+y"`, of the object or of a compound's `part`):
//!   `count` points uniform on the face, or a grid of `spacing_m` that
//!   reaches both ends of each edge (the face's edges are placements too).
//! - Anything else (the whole surface, a part, a `within` box): parry's
//!   triangulation of each convex piece (boxes, spheres, cylinders, capsules,
//!   convex and triangle meshes), a triangle chosen by area and a point
//!   uniform on it, projected back onto the exact surface; its normal is the
//!   surface's (the gradient of the signed distance) or, on an edge, the
//!   triangle's. `spacing_m` there means `area / spacing_m^2` samples.
//!   Points on a compound's part that lie inside another part are not on the
//!   surface and are dropped.
//! - `within = { min, max }` keeps the points inside that box of `{b}`:
//!   `count` points of the region (draws outside it are drawn again, up to
//!   [`DRAWS_PER_POINT`] a point: a region that small is an error), and
//!   with `spacing_m` the points of the surface's grid or density inside it.
//! - `pair = ["c1", "c2"]`: for each point of `c1` the line along its inward
//!   normal is followed through the object (parry's ray cast) to where it
//!   leaves; `c2` touches there, pushing along the surface's inward normal.
//!   `aperture_m = [min, max]` keeps the pairs whose points are that far apart.
//!
//! Fingers sampled on their own combine with the pair (and each other) as a
//! Cartesian product, first planned finger outermost. The sampler is a
//! SplitMix64 stream per finger from the table's `seed`: the same seed gives
//! the same candidates, in the same order, on every machine.

use grasp_scene::{
    from_parry_pose, from_parry_vec, to_parry_vec, BoxFace, PlanFingerModel, SampleAmount, Scenario, SceneModel,
};
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::{Shape, SharedShape};

use crate::candidate::{Candidate, FingerPlacement};
use crate::error::PlanError;

/// A point of the surface and the direction a finger pushes there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// `{b}`, m.
    pub point_m: Vector3<f64>,
    /// The inward normal, `{b}`.
    pub inward: Unit<Vector3<f64>>,
}

/// The candidates a `[plan]` table gives, and what the sampler dropped.
#[derive(Clone, Debug)]
pub struct Sampled {
    /// The candidates, ids `s0`, `s1`, ...
    pub candidates: Vec<Candidate>,
    /// Pairs dropped for an aperture outside `aperture_m`.
    pub outside_aperture: usize,
    /// Points of the pair's first finger whose line never left the object (none, in practice).
    pub no_exit: usize,
}

/// A deterministic stream of uniform numbers (SplitMix64).
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A stream from a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A convex piece of the object's surface: its shape and where it sits in `{b}`.
struct Piece<'a> {
    shape: &'a dyn Shape,
    body_from_piece: Isometry3<f64>,
}

fn transform(iso: &Isometry3<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    (iso * Point3::from(*p)).coords
}

/// The pieces of the object (a compound's parts, or the shape itself).
fn pieces(model: &SceneModel) -> Vec<Piece<'_>> {
    let s = &model.object.shape;
    match s.shape.as_compound() {
        Some(c) => c
            .shapes()
            .iter()
            .map(|(pose, part)| Piece {
                shape: part.as_ref(),
                body_from_piece: s.owner_from_shape * from_parry_pose(pose),
            })
            .collect(),
        None => vec![Piece { shape: s.shape.as_ref(), body_from_piece: s.owner_from_shape }],
    }
}

/// True when `p` ({b}) lies inside a piece other than `own` (not on the object's surface).
fn inside_other(pieces: &[Piece<'_>], own: usize, p: &Vector3<f64>) -> bool {
    pieces.iter().enumerate().any(|(j, q)| {
        if j == own {
            return false;
        }
        let local = transform(&q.body_from_piece.inverse(), p);
        let proj = q.shape.project_local_point(to_parry_vec(&local), false);
        proj.is_inside && (from_parry_vec(proj.point) - local).norm() > 1e-9
    })
}

/// Vertices and triangles (indices into the vertices) of a mesh.
type Mesh = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// The triangles of a convex piece in its own frame.
fn triangles(shape: &dyn Shape) -> Option<Mesh> {
    let (v, i) = if let Some(b) = shape.as_cuboid() {
        b.to_trimesh()
    } else if let Some(b) = shape.as_ball() {
        b.to_trimesh(48, 24)
    } else if let Some(c) = shape.as_cylinder() {
        c.to_trimesh(48)
    } else if let Some(c) = shape.as_capsule() {
        c.to_trimesh(48, 24)
    } else if let Some(c) = shape.as_convex_polyhedron() {
        c.to_trimesh()
    } else if let Some(m) = shape.as_trimesh() {
        (m.vertices().to_vec(), m.indices().to_vec())
    } else {
        return None;
    };
    Some((v.into_iter().map(from_parry_vec).collect(), i))
}

/// How many draws a `count` point may take before the region is called too
/// small a share of the surface or face to sample (`within` off most of it).
pub const DRAWS_PER_POINT: usize = 1000;

/// Draws `n` points with `draw` (which gives `None` for a point outside the
/// region) until `n` are kept, or fails after `n * DRAWS_PER_POINT` draws.
fn draw_count(
    scenario: &Scenario,
    pf: &PlanFingerModel,
    n: usize,
    mut draw: impl FnMut() -> Option<SurfacePoint>,
) -> Result<Vec<SurfacePoint>, PlanError> {
    let mut out = Vec::with_capacity(n);
    let budget = n.saturating_mul(DRAWS_PER_POINT);
    let mut draws = 0;
    while out.len() < n && draws < budget {
        draws += 1;
        if let Some(p) = draw() {
            out.push(p);
        }
    }
    if out.len() < n && !out.is_empty() {
        return Err(scenario
            .error_at(
                format!("{}.count", pf.field),
                format!(
                    "{} of {n} points fell in the region after {draws} draws: it is too small a share of the surface \
                     (widen `within`, or give `spacing_m`)",
                    out.len()
                ),
            )
            .into());
    }
    Ok(out)
}

fn in_box(p: &Vector3<f64>, within: &Option<[Vector3<f64>; 2]>) -> bool {
    within.as_ref().is_none_or(|[lo, hi]| (0..3).all(|k| p[k] >= lo[k] - 1e-12 && p[k] <= hi[k] + 1e-12))
}

/// The surface points of one planned finger.
pub fn region_points(
    scenario: &Scenario,
    model: &SceneModel,
    pf: &PlanFingerModel,
    rng: &mut SplitMix64,
) -> Result<Vec<SurfacePoint>, PlanError> {
    let all = pieces(model);
    let chosen: Vec<usize> = match pf.part {
        Some(k) => vec![k],
        None => (0..all.len()).collect(),
    };
    let out = match pf.face {
        Some(face) => face_points(scenario, &all, chosen[0], face, pf, rng)?,
        None => surface_points(scenario, model, &all, &chosen, pf, rng)?,
    };
    if out.is_empty() {
        return Err(scenario
            .error_at(
                pf.field.clone(),
                "the region holds no point of the object's surface (is `within` off the part or face?)",
            )
            .into());
    }
    Ok(out)
}

/// Points on one face of box piece `k`: uniform (`count`) or a grid (`spacing_m`).
fn face_points(
    scenario: &Scenario,
    all: &[Piece<'_>],
    k: usize,
    face: BoxFace,
    pf: &PlanFingerModel,
    rng: &mut SplitMix64,
) -> Result<Vec<SurfacePoint>, PlanError> {
    let mut out = Vec::new();
    let piece = &all[k];
    let Some(b) = piece.shape.as_cuboid() else {
        return Err(scenario.error_at(format!("{}.face", pf.field), "is not on a box").into());
    };
    let h = from_parry_vec(b.half_extents);
    let (u, v) = ((face.axis + 1) % 3, (face.axis + 2) % 3);
    let mut e = Vector3::zeros();
    e[face.axis] = face.sign;
    let inward = Unit::new_normalize(-(piece.body_from_piece.rotation * e));
    let at = |a: f64, c: f64| -> Option<SurfacePoint> {
        let mut local = Vector3::zeros();
        local[face.axis] = face.sign * h[face.axis];
        local[u] = a;
        local[v] = c;
        let p = transform(&piece.body_from_piece, &local);
        (in_box(&p, &pf.within_m) && !inside_other(all, k, &p)).then_some(SurfacePoint { point_m: p, inward })
    };
    match pf.amount {
        SampleAmount::Count(n) => {
            out = draw_count(scenario, pf, n, || {
                let a = (2.0 * rng.uniform() - 1.0) * h[u];
                let c = (2.0 * rng.uniform() - 1.0) * h[v];
                at(a, c)
            })?;
        }
        SampleAmount::Spacing(s) => {
            let grid = |half: f64| -> Vec<f64> {
                let len = 2.0 * half;
                let n = (len / s + 1e-9).floor() as usize + 1;
                let start = -half + (len - (n - 1) as f64 * s) / 2.0;
                (0..n).map(|i| if n == 1 { 0.0 } else { start + i as f64 * s }).collect()
            };
            let (gu, gv) = (grid(h[u]), grid(h[v]));
            if gu.len().saturating_mul(gv.len()) > grasp_scene::limits::MAX_PLAN_SAMPLES {
                return Err(scenario
                    .error_at(
                        format!("{}.spacing_m", pf.field),
                        format!(
                            "gives {} x {} points, more than {}: a larger spacing",
                            gu.len(),
                            gv.len(),
                            grasp_scene::limits::MAX_PLAN_SAMPLES
                        ),
                    )
                    .into());
            }
            for a in &gu {
                for c in &gv {
                    out.extend(at(*a, *c));
                }
            }
        }
    }
    Ok(out)
}

/// Points spread uniformly by area over the chosen pieces' surfaces
/// (parry's triangulation, each point projected back onto its piece).
fn surface_points(
    scenario: &Scenario,
    model: &SceneModel,
    all: &[Piece<'_>],
    chosen: &[usize],
    pf: &PlanFingerModel,
    rng: &mut SplitMix64,
) -> Result<Vec<SurfacePoint>, PlanError> {
    // triangles of the chosen pieces in {b}, with their areas and owner
    let mut tris: Vec<([Vector3<f64>; 3], usize)> = Vec::new();
    for &k in chosen {
        let piece = &all[k];
        let Some((v, idx)) = triangles(piece.shape) else {
            return Err(scenario.error_at(pf.field.clone(), "parry cannot triangulate this shape").into());
        };
        for t in idx {
            let p = t.map(|i| transform(&piece.body_from_piece, &v[i as usize]));
            tris.push((p, k));
        }
    }
    let areas: Vec<f64> = tris.iter().map(|(p, _)| 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm()).collect();
    let total: f64 = areas.iter().sum();
    let (n, count) = match pf.amount {
        SampleAmount::Count(n) => (n, true),
        SampleAmount::Spacing(s) => {
            let n = (total / (s * s)).ceil();
            if n > grasp_scene::limits::MAX_PLAN_SAMPLES as f64 {
                return Err(scenario
                    .error_at(
                        format!("{}.spacing_m", pf.field),
                        format!(
                            "gives {n} points over {total:.4} m^2, more than {}: a larger spacing",
                            grasp_scene::limits::MAX_PLAN_SAMPLES
                        ),
                    )
                    .into());
            }
            ((n as usize).max(1), false)
        }
    };
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut acc = 0.0;
    for a in &areas {
        acc += a;
        cumulative.push(acc);
    }
    let mut draw = || -> Option<SurfacePoint> {
        let x = rng.uniform() * total;
        let t = cumulative.partition_point(|c| *c <= x).min(tris.len() - 1);
        let (p, k) = &tris[t];
        let (mut r1, mut r2) = (rng.uniform(), rng.uniform());
        if r1 + r2 > 1.0 {
            r1 = 1.0 - r1;
            r2 = 1.0 - r2;
        }
        let q = p[0] + (p[1] - p[0]) * r1 + (p[2] - p[0]) * r2;
        // back onto the exact surface of the piece (a sphere's chord point onto the sphere)
        let piece = &all[*k];
        let local = transform(&piece.body_from_piece.inverse(), &q);
        let proj = piece.shape.project_local_point(to_parry_vec(&local), false);
        let on = transform(&piece.body_from_piece, &from_parry_vec(proj.point));
        if !in_box(&on, &pf.within_m) || inside_other(all, *k, &on) {
            return None;
        }
        let inward = grasp_scene::default_approach(&model.object, &on).unwrap_or_else(|| {
            let mut nrm = (p[1] - p[0]).cross(&(p[2] - p[0]));
            let centroid = transform(&piece.body_from_piece, &Vector3::zeros());
            if nrm.dot(&(q - centroid)) > 0.0 {
                nrm = -nrm;
            }
            Unit::new_normalize(nrm)
        });
        Some(SurfacePoint { point_m: on, inward })
    };
    if count {
        return draw_count(scenario, pf, n, draw);
    }
    // `spacing_m`: the density of the whole surface, kept where it is in the region
    Ok((0..n).filter_map(|_| draw()).collect())
}

/// Where the line from `p` along `dir` (into the object) leaves the object,
/// `{b}`, and the surface's inward normal there (parry's ray cast: the face
/// the line leaves through, also on an edge).
#[must_use]
pub fn exit_point(
    shape: &SharedShape,
    body_from_shape: &Isometry3<f64>,
    p: &Vector3<f64>,
    dir: &Vector3<f64>,
) -> Option<SurfacePoint> {
    let shape_from_body = body_from_shape.inverse();
    let d_local = shape_from_body.rotation * dir;
    let mut origin = transform(&shape_from_body, p) + d_local * 1e-7;
    for _ in 0..32 {
        let ray = Ray::new(to_parry_vec(&origin), to_parry_vec(&d_local));
        let hit = shape.cast_local_ray_and_get_normal(&ray, 1e4, false)?;
        let at = origin + d_local * hit.time_of_impact;
        let beyond = at + d_local * 1e-7;
        if !shape.contains_local_point(to_parry_vec(&beyond)) {
            let mut outward = from_parry_vec(hit.normal);
            if outward.dot(&d_local) < 0.0 {
                outward = -outward;
            }
            let inward = Unit::try_new(-(body_from_shape.rotation * outward), 1e-12)?;
            return Some(SurfacePoint { point_m: transform(body_from_shape, &at), inward });
        }
        origin = beyond;
    }
    None
}

/// Every candidate of the variant's `[plan]`; `None` when it has none.
pub fn sample_candidates(scenario: &Scenario, variant: usize) -> Result<Option<Sampled>, PlanError> {
    let model = &scenario.variants[variant];
    let Some(plan) = &model.plan else { return Ok(None) };
    let mut groups: Vec<Vec<Vec<FingerPlacement>>> = Vec::new();
    let (mut outside_aperture, mut no_exit) = (0, 0);
    for pf in &plan.fingers {
        let mut rng = SplitMix64::new(plan.seed ^ (pf.finger as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
        let points = region_points(scenario, model, pf, &mut rng)?;
        let place =
            |finger: usize, p: &SurfacePoint| FingerPlacement { finger, at_m: p.point_m, approach: Some(p.inward) };
        let group: Vec<Vec<FingerPlacement>> = match plan.pair {
            Some([first, second]) if first == pf.finger => {
                let mut g = Vec::new();
                for p in &points {
                    let s = &model.object.shape;
                    let Some(exit) = exit_point(&s.shape, &s.owner_from_shape, &p.point_m, &p.inward) else {
                        no_exit += 1;
                        continue;
                    };
                    let aperture = (exit.point_m - p.point_m).norm();
                    if let Some([lo, hi]) = plan.aperture_m {
                        if aperture < lo || aperture > hi {
                            outside_aperture += 1;
                            continue;
                        }
                    }
                    g.push(vec![place(first, p), place(second, &exit)]);
                }
                g
            }
            _ => points.iter().map(|p| vec![place(pf.finger, p)]).collect(),
        };
        if group.is_empty() {
            return Err(scenario
                .error_at(
                    "plan.aperture_m",
                    format!("no pair of {} is within the aperture range ({outside_aperture} outside it)", pf.field),
                )
                .into());
        }
        groups.push(group);
    }
    let total = groups.iter().try_fold(1usize, |n, g| n.checked_mul(g.len())).unwrap_or(usize::MAX);
    if total > grasp_scene::limits::MAX_PLAN_CANDIDATES {
        let sizes: Vec<String> = groups.iter().map(|g| g.len().to_string()).collect();
        return Err(scenario
            .error_at(
                "plan",
                format!(
                    "{} candidates ({}) are more than {}: sample fewer points",
                    total,
                    sizes.join(" x "),
                    grasp_scene::limits::MAX_PLAN_CANDIDATES
                ),
            )
            .into());
    }
    let mut candidates = Vec::with_capacity(total);
    for n in 0..total {
        let mut rest = n;
        let mut fingers = Vec::new();
        for g in groups.iter().rev() {
            fingers.extend(g[rest % g.len()].iter().cloned());
            rest /= g.len();
        }
        fingers.sort_by_key(|p| p.finger);
        candidates.push(Candidate { id: format!("s{n}"), fingers });
    }
    Ok(Some(Sampled { candidates, outside_aperture, no_exit }))
}
