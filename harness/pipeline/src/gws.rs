//! The boundary of the grasp wrench space (SPEC section 3's set, external
//! wrench included) at one pose, restricted to a 2D or 3D subspace of wrench
//! coordinates in `{b}`.
//!
//! Method: ray shooting from the origin of the subspace (or the slice's
//! point) along directions spread evenly (even angles in 2D, a Fibonacci
//! sphere in 3D), one SOCP per direction, solved in parallel with the problem
//! structure reused per thread. When the origin is not inside the set (some
//! ray has `t <= 0`), the rays do not describe the boundary and the support
//! function is used instead: the support point of the set in each direction
//! (directions where the set is unbounded are reported and skipped). When no
//! wrench of the subspace can be produced at all (the object cannot be held
//! there), that is the result. Every boundary point is verified: moved 0.1%
//! outward from the centre it is outside the set, 0.1% inward it is inside.

use std::fmt::Write as _;
use std::time::Instant;

use grasp_metric::{even_directions, GraspProblem, MetricSettings, MetricSolver, Probe, WRENCH_AXES};
use grasp_scene::{compile_pose, task_in_body, Scenario};
use nalgebra::Vector6;
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::Serialize;

use crate::error::PipelineError;
use crate::evaluate::case_dir_name;

/// Fewest directions a boundary is computed from.
pub const MIN_DIRECTIONS: usize = 8;

/// What to compute: the case, the pose, the wrench axes, the directions.
#[derive(Clone, Debug, PartialEq)]
pub struct GwsRequest {
    /// Case id, as in results.json.
    pub case: String,
    /// Pose index along the motion.
    pub pose: usize,
    /// Wrench axes of the subspace (indices into [`WRENCH_AXES`]), 2 or 3, distinct.
    pub axes: Vec<usize>,
    /// Number of directions (at least [`MIN_DIRECTIONS`]).
    pub directions: usize,
    /// Restrict to the plane where this axis (one of `axes`) has this value.
    pub slice: Option<(usize, f64)>,
}

/// The index of a wrench axis name (`fx` .. `tz`; `taux`/`mx` for `tx` and so on).
pub fn axis_index(name: &str) -> Result<usize, PipelineError> {
    let n = name.trim().to_ascii_lowercase();
    let n = match n.as_str() {
        "taux" | "mx" => "tx",
        "tauy" | "my" => "ty",
        "tauz" | "mz" => "tz",
        other => other,
    };
    WRENCH_AXES.iter().position(|a| *a == n).ok_or_else(|| {
        PipelineError::request(
            "--axes/--slice",
            format!("unknown wrench axis {name:?}; valid: {}", WRENCH_AXES.join(", ")),
        )
    })
}

impl GwsRequest {
    /// A request from the command line's words: `axes` as `fx,fz,ty`, `slice` as `AXIS=VALUE`.
    pub fn parse(
        case: &str,
        pose: usize,
        axes: &str,
        directions: usize,
        slice: Option<&str>,
    ) -> Result<Self, PipelineError> {
        let axis_list: Vec<usize> = axes.split(',').map(axis_index).collect::<Result<_, _>>()?;
        if axis_list.len() < 2
            || axis_list.len() > 3
            || (1..axis_list.len()).any(|i| axis_list[..i].contains(&axis_list[i]))
        {
            return Err(PipelineError::request("--axes", format!("give 2 or 3 distinct wrench axes, got {axes:?}")));
        }
        let slice = match slice {
            None => None,
            Some(s) => {
                let (a, v) = s
                    .split_once('=')
                    .ok_or_else(|| PipelineError::request("--slice", format!("expected AXIS=VALUE, got {s:?}")))?;
                let a = axis_index(a)?;
                if !axis_list.contains(&a) {
                    return Err(PipelineError::request(
                        "--slice",
                        format!("{} is not one of --axes {axes}", WRENCH_AXES[a]),
                    ));
                }
                let v: f64 = v
                    .trim()
                    .parse()
                    .map_err(|_| PipelineError::request("--slice", format!("{v:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(PipelineError::request("--slice", "the value must be finite"));
                }
                Some((a, v))
            }
        };
        if axis_list.iter().filter(|a| Some(**a) != slice.map(|s| s.0)).count() < 2 {
            return Err(PipelineError::request("--slice", "leaves fewer than 2 axes: give 3 axes to slice"));
        }
        if directions < MIN_DIRECTIONS {
            return Err(PipelineError::request("--directions", format!("at least {MIN_DIRECTIONS}, got {directions}")));
        }
        Ok(Self { case: case.to_string(), pose, axes: axis_list, directions, slice })
    }

    /// The axes that vary (the slice's axis removed).
    #[must_use]
    pub fn free_axes(&self) -> Vec<usize> {
        self.axes.iter().copied().filter(|a| Some(*a) != self.slice.map(|s| s.0)).collect()
    }
}

/// How the boundary was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GwsMethod {
    /// Rays from the origin (inside the set).
    RayShooting,
    /// Support points (the origin is outside the set).
    SupportFunction,
    /// The set is empty: nothing to find.
    None,
}

/// A boundary point.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct BoundaryPoint {
    /// The unit direction in the free axes.
    pub direction: Vec<f64>,
    /// The point, in the free axes (N, N·m).
    #[serde(rename = "point")]
    pub coords: Vec<f64>,
    /// The ray length or support value.
    pub value: f64,
    /// The task whose wrench direction this is, if any.
    #[serde(skip)]
    pub task: Option<String>,
}

/// A task wrench on the boundary.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TaskOnBoundary {
    /// The task's name.
    pub task: String,
    /// Its boundary point.
    pub wrench: Vec<f64>,
    /// The ray length: the task's `eta`.
    pub eta: f64,
}

/// The slice of a boundary.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct GwsSlice {
    /// The sliced axis.
    pub axis: String,
    /// Its value.
    pub value: f64,
}

/// How many boundary points passed the 0.1% verification.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
pub struct Verification {
    /// Inside at 0.999 of the way from the centre.
    #[serde(rename = "inside_at_0.999")]
    pub inside: usize,
    /// Outside at 1.001.
    #[serde(rename = "outside_at_1.001")]
    pub outside: usize,
    /// Of this many points.
    pub of: usize,
}

/// The boundary (`gws.json`).
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct GwsBoundary {
    /// The scenario's name.
    pub scenario: String,
    /// The case id.
    pub case: String,
    /// The pose index.
    pub pose: usize,
    /// Its motion coordinate.
    pub s: f64,
    /// The free axes' names.
    pub axes: Vec<&'static str>,
    /// The slice, if any.
    pub slice: Option<GwsSlice>,
    /// How the boundary was found.
    pub method: GwsMethod,
    /// Every ray had a positive length: the origin is inside the set.
    pub origin_inside: bool,
    /// No wrench of the subspace can be produced.
    pub empty: bool,
    /// Directions tried.
    pub directions: usize,
    /// Boundary points found.
    pub points: usize,
    /// Directions in which the set is unbounded (skipped).
    pub unbounded_directions: usize,
    /// Solves that failed.
    pub solver_failures: usize,
    /// The verification.
    pub verified: Verification,
    /// Wall time of the boundary's solves, s.
    pub solve_s: f64,
    /// With the verification, s.
    pub total_s: f64,
    /// The task wrenches on the boundary.
    pub tasks: Vec<TaskOnBoundary>,
    /// The boundary points.
    pub boundary: Vec<BoundaryPoint>,
    /// Triangles of a 3D boundary (indices into `boundary`).
    pub faces: Vec<[usize; 3]>,
    /// The closed polygon of a 2D boundary (indices into `boundary`, in order).
    #[serde(skip)]
    pub polygon: Vec<usize>,
}

/// One probe of the set along a direction of the free axes (a ray or a support point).
type ProbeFn<'a> =
    dyn Fn(&mut MetricSolver, &GraspProblem, &[f64]) -> Result<Probe, grasp_metric::MetricError> + Sync + 'a;

fn solver_per_thread(settings: &MetricSettings) -> MetricSolver {
    // the settings were validated by the first MetricSolver::new of gws_boundary
    MetricSolver::new(settings.clone()).unwrap_or_else(|e| unreachable!("validated settings: {e}"))
}

/// Computes the boundary of a scenario's grasp wrench space at one pose.
pub fn gws_boundary(scenario: &Scenario, request: &GwsRequest) -> Result<GwsBoundary, PipelineError> {
    let Some(case) = scenario.cases.iter().find(|c| c.id == request.case) else {
        let ids: Vec<&str> = scenario.cases.iter().map(|c| c.id.as_str()).collect();
        return Err(PipelineError::request(
            "--case",
            format!("no case {:?} in {}; cases are {ids:?}", request.case, scenario.name),
        ));
    };
    let poses = scenario.poses(case.variant);
    let Some(pose) = poses.get(request.pose) else {
        return Err(PipelineError::request(
            "--pose",
            format!("{} is out of range 0..{}", request.pose, poses.len().saturating_sub(1)),
        ));
    };
    let model = scenario.model(case);
    let problem = compile_pose(model, &model.tasks[case.task], pose).map_err(|e| {
        PipelineError::request(scenario.path.display().to_string(), format!("{}: {}", e.field, e.message))
    })?;
    let free = request.free_axes();
    let (slice_axis, slice_value) = request.slice.map_or((None, 0.0), |(a, v)| (Some(a), v));
    let mut origin = Vector6::zeros();
    if let Some(a) = slice_axis {
        origin[a] = slice_value;
    }
    // Directions: evenly spread, plus every task wrench of the scenario that
    // lies in the subspace (so that it is a vertex of the computed boundary).
    let mut dirs: Vec<(Vec<f64>, Option<String>)> =
        even_directions(free.len(), request.directions).into_iter().map(|d| (d, None)).collect();
    for t in &model.tasks {
        let u = task_in_body(model, t, pose).unit_wrench().to_vector();
        let outside: f64 = (0..6).filter(|a| !free.contains(a)).map(|a| u[a].abs()).sum();
        let inside: Vec<f64> = free.iter().map(|&a| u[a]).collect();
        let n = inside.iter().map(|v| v * v).sum::<f64>().sqrt();
        if outside < 1e-9 && n > 1e-9 && slice_value == 0.0 {
            dirs.push((inside.iter().map(|v| v / n).collect(), Some(t.name.clone())));
        }
    }
    let start = Instant::now();
    let settings = MetricSettings::default();
    MetricSolver::new(settings.clone())?;
    let solve_all = |probe: &ProbeFn<'_>| {
        dirs.par_iter()
            .map_init(|| solver_per_thread(&settings), |solver, (d, _)| probe(solver, &problem, d))
            .collect::<Result<Vec<Probe>, _>>()
    };
    let embed = |d: &[f64]| {
        let mut w = Vector6::zeros();
        for (k, &a) in free.iter().enumerate() {
            w[a] = d[k];
        }
        w
    };
    let rays = solve_all(&|solver, problem, d| solver.ray(problem, &origin, &embed(d)))?;
    let point = |d: &[f64], task: &Option<String>, value: f64, wrench: &Vector6<f64>| BoundaryPoint {
        direction: d.to_vec(),
        coords: free.iter().map(|&a| wrench[a]).collect(),
        value,
        task: task.clone(),
    };
    let mut method = GwsMethod::RayShooting;
    let mut unbounded_directions = 0;
    let empty = rays.iter().any(|r| matches!(r, Probe::Empty));
    let origin_inside = rays.iter().all(|r| matches!(r, Probe::Optimal { value, .. } if *value > 1e-9));
    let mut points = Vec::new();
    if empty {
        method = GwsMethod::None;
    } else if origin_inside {
        for ((d, task), r) in dirs.iter().zip(&rays) {
            if let Probe::Optimal { value, wrench } = r {
                points.push(point(d, task, *value, wrench));
            }
        }
    } else {
        method = GwsMethod::SupportFunction;
        let basis: Vec<Vector6<f64>> = free.iter().map(|&a| Vector6::ith(a, 1.0)).collect();
        let supports = solve_all(&|solver, problem, d| solver.support(problem, &origin, &basis, d))?;
        for ((d, task), r) in dirs.iter().zip(&supports) {
            match r {
                Probe::Optimal { value, wrench } => points.push(point(d, task, *value, wrench)),
                Probe::Unbounded(_) => unbounded_directions += 1,
                _ => {}
            }
        }
    }
    let solver_failures = rays.iter().filter(|r| matches!(r, Probe::Failure(_))).count();
    let solve_s = start.elapsed().as_secs_f64();

    // Verification: 0.1% outward is outside, 0.1% inward inside.
    let centre: Vec<f64> = if method == GwsMethod::RayShooting || points.is_empty() {
        free.iter().map(|&a| origin[a]).collect()
    } else {
        (0..free.len()).map(|k| points.iter().map(|p| p.coords[k]).sum::<f64>() / points.len() as f64).collect()
    };
    let at = |p: &BoundaryPoint, scale: f64| {
        let mut w = origin;
        for (k, &a) in free.iter().enumerate() {
            w[a] = centre[k] + scale * (p.coords[k] - centre[k]);
        }
        w
    };
    let checks: Vec<(bool, bool)> = points
        .par_iter()
        .map_init(
            || solver_per_thread(&settings),
            |solver, p| {
                Ok::<_, grasp_metric::MetricError>((
                    solver.contains(&problem, &at(p, 0.999))?,
                    !solver.contains(&problem, &at(p, 1.001))?,
                ))
            },
        )
        .collect::<Result<_, _>>()?;
    let verified = Verification {
        inside: checks.iter().filter(|c| c.0).count(),
        outside: checks.iter().filter(|c| c.1).count(),
        of: points.len(),
    };
    let total_s = start.elapsed().as_secs_f64();
    // The boundary's connectivity: triangles in 3D, the closed polygon in 2D.
    let faces = if free.len() == 3 { triangulate(&points) } else { Vec::new() };
    let polygon = if free.len() == 2 { polygon_order(&points) } else { Vec::new() };
    let tasks = points
        .iter()
        .filter_map(|p| {
            p.task.as_ref().map(|t| TaskOnBoundary { task: t.clone(), wrench: p.coords.clone(), eta: p.value })
        })
        .collect();
    Ok(GwsBoundary {
        scenario: scenario.name.clone(),
        case: case.id.clone(),
        pose: request.pose,
        s: pose.s,
        axes: free.iter().map(|&a| WRENCH_AXES[a]).collect(),
        slice: slice_axis.map(|a| GwsSlice { axis: WRENCH_AXES[a].to_string(), value: slice_value }),
        method,
        origin_inside,
        empty,
        directions: dirs.len(),
        points: points.len(),
        unbounded_directions,
        solver_failures,
        verified,
        solve_s,
        total_s,
        tasks,
        boundary: points,
        faces,
        polygon,
    })
}

impl GwsBoundary {
    /// Every point verified and no solver failure.
    #[must_use]
    pub fn verified_ok(&self) -> bool {
        self.verified.inside == self.points && self.verified.outside == self.points && self.solver_failures == 0
    }

    /// The folder name of the boundary under `OUT/<scenario>/gws/`:
    /// `<case>_pose<K>_<axes>[_<axis>=<value>]`; a slice value whose decimal
    /// form is long (`1e-300`) is written in scientific notation, so that the
    /// name stays short whatever the value.
    #[must_use]
    pub fn dir_name(&self) -> String {
        let short = |v: f64| {
            let plain = format!("{v}");
            if plain.len() <= 12 {
                plain
            } else {
                format!("{v:e}")
            }
        };
        let slice = self.slice.as_ref().map(|s| format!("_{}={}", s.axis, short(s.value))).unwrap_or_default();
        format!("{}_pose{}_{}{}", case_dir_name(&self.case), self.pose, self.axes.join("-"), slice)
    }

    /// `gws.json`.
    pub fn to_json(&self) -> Result<String, PipelineError> {
        serde_json::to_string_pretty(self).map_err(|source| PipelineError::Json { what: "gws.json", source })
    }

    /// `boundary.csv`: direction, point, value, task per boundary point.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut csv = String::new();
        let d_names: Vec<String> = self.axes.iter().map(|a| format!("d_{a}")).collect();
        let _ = writeln!(csv, "{},{},value,task", d_names.join(","), self.axes.join(","));
        for p in &self.boundary {
            let d: Vec<String> = p.direction.iter().map(|v| format!("{v}")).collect();
            let c: Vec<String> = p.coords.iter().map(|v| format!("{v}")).collect();
            let _ = writeln!(csv, "{},{},{},{}", d.join(","), c.join(","), p.value, p.task.as_deref().unwrap_or(""));
        }
        csv
    }

    /// `boundary.obj`: the vertices, then the faces (3D) or one closed polyline (2D).
    #[must_use]
    pub fn to_obj(&self) -> String {
        let mut obj = format!("# grasp wrench space boundary; vertex coordinates are ({})\n", self.axes.join(", "));
        for p in &self.boundary {
            let z = p.coords.get(2).copied().unwrap_or(0.0);
            let _ = writeln!(obj, "v {} {} {}", p.coords[0], p.coords[1], z);
        }
        if self.axes.len() == 3 {
            for f in &self.faces {
                let _ = writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
            }
        } else {
            let idx: Vec<String> =
                self.polygon.iter().chain(self.polygon.first()).map(|i| (i + 1).to_string()).collect();
            let _ = writeln!(obj, "l {}", idx.join(" "));
        }
        obj
    }

    /// The surface for the recorders.
    #[must_use]
    pub fn surface(&self) -> grasp_record::GwsSurface {
        let xyz = |p: &BoundaryPoint| [p.coords[0], p.coords[1], p.coords.get(2).copied().unwrap_or(0.0)];
        grasp_record::GwsSurface {
            scenario: self.scenario.clone(),
            case: self.case.clone(),
            pose: self.pose,
            axes: self.axes.iter().map(|a| a.to_string()).collect(),
            method: serde_json::to_value(self.method)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            points: self.boundary.iter().map(xyz).collect(),
            triangles: self.faces.iter().map(|f| [f[0] as u32, f[1] as u32, f[2] as u32]).collect(),
            polygon: self.polygon.iter().map(|&i| i as u32).collect(),
            tasks: self
                .boundary
                .iter()
                .filter_map(|p| {
                    p.task.as_ref().map(|t| grasp_record::GwsTask { name: t.clone(), point: xyz(p), eta: p.value })
                })
                .collect(),
        }
    }
}

/// Triangles of a 3D boundary: the convex hull of the unit directions
/// (every direction of a Fibonacci sphere is a hull vertex), whose faces map
/// to the boundary points of the same directions.
fn triangulate(points: &[BoundaryPoint]) -> Vec<[usize; 3]> {
    use parry3d_f64::math::Vector as PVector;
    let dirs: Vec<PVector> =
        points.iter().map(|p| PVector::new(p.direction[0], p.direction[1], p.direction[2])).collect();
    if dirs.len() < 4 {
        return Vec::new();
    }
    let (verts, faces) = parry3d_f64::transformation::convex_hull(&dirs);
    let index_of = |v: &PVector| {
        dirs.iter().position(|d| (d.x - v.x).abs() < 1e-12 && (d.y - v.y).abs() < 1e-12 && (d.z - v.z).abs() < 1e-12)
    };
    let map: Vec<Option<usize>> = verts.iter().map(index_of).collect();
    faces.iter().filter_map(|f| Some([map[f[0] as usize]?, map[f[1] as usize]?, map[f[2] as usize]?])).collect()
}

/// Points of a 2D boundary in angular order about their centroid.
#[must_use]
pub fn polygon_order(points: &[BoundaryPoint]) -> Vec<usize> {
    let n = points.len().max(1) as f64;
    let cx = points.iter().map(|p| p.coords[0]).sum::<f64>() / n;
    let cy = points.iter().map(|p| p.coords[1]).sum::<f64>() / n;
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let aa = (points[a].coords[1] - cy).atan2(points[a].coords[0] - cx);
        let bb = (points[b].coords[1] - cy).atan2(points[b].coords[0] - cx);
        aa.total_cmp(&bb)
    });
    order
}
