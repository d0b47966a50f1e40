//! What to compute: the case, the pose, the wrench axes of the subspace,
//! the number of directions, an optional slice; read from the command line's words.

use grasp_metric::WRENCH_AXES;

use crate::error::PipelineError;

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
    /// The axes were given (`--axes`), not [`DEFAULT_AXES`]: where the set is
    /// unbounded along the defaults, others are chosen only when not given.
    pub axes_given: bool,
}

/// The axes of a request that gives none.
pub const DEFAULT_AXES: &str = "fx,fz,ty";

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
    /// A request from the command line's words: `axes` as `fx,fz,ty`
    /// ([`DEFAULT_AXES`] when `None`), `slice` as `AXIS=VALUE`.
    pub fn parse(
        case: &str,
        pose: usize,
        axes: Option<&str>,
        directions: usize,
        slice: Option<&str>,
    ) -> Result<Self, PipelineError> {
        let axes_given = axes.is_some();
        let axes = axes.unwrap_or(DEFAULT_AXES);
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
        Ok(Self { case: case.to_string(), pose, axes: axis_list, directions, slice, axes_given })
    }

    /// The axes that vary (the slice's axis removed).
    #[must_use]
    pub fn free_axes(&self) -> Vec<usize> {
        self.axes.iter().copied().filter(|a| Some(*a) != self.slice.map(|s| s.0)).collect()
    }
}
