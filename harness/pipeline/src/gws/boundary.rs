//! The boundary found (`gws.json`): its points, how they were found, the
//! verification, the task wrenches on it and its connectivity.

use grasp_metric::StatusKind;
use schemars::JsonSchema;
use serde::Serialize;

use crate::evaluate::case_dir_name;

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
    /// How far the boundary reaches along the task's unit wrench: the ray
    /// length where the rays start inside the set (`ray_shooting`), else the
    /// support value (`support_function`), which is not the task's `eta`.
    pub boundary_value: f64,
    /// The task's `eta` at this pose, as `harness run` computes it (`null`
    /// when that solve has no optimum: `eta_status` says why).
    pub eta: Option<f64>,
    /// The status of that solve.
    pub eta_status: StatusKind,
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
    /// Why these axes where none were given: the defaults saw a set
    /// unbounded in every direction (a joint carries those wrenches).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axes_note: Option<String>,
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
}
