//! A `[[load]]`: an external wrench on the object besides its weight.

use grasp_metric::MAX_WRENCH;
use nalgebra::Vector3;

use super::task::frame_of;
use crate::error::{field_err, FieldError};
use crate::file::{LoadFile, Vec3};
use crate::model::LoadModel;
use crate::resolve::{show, Resolver};

/// A wrench component within ±[`MAX_WRENCH`].
fn wrench_part(r: &Resolver, v: &Option<Vec3>, path: &str, unit: &str) -> Result<Vector3<f64>, FieldError> {
    let x = r.vec3_or(v, path, Vector3::zeros())?;
    for k in 0..3 {
        if x[k].abs() > MAX_WRENCH {
            return field_err(
                format!("{path}[{k}]"),
                format!("must be within ±{:e} {unit}, got {}", MAX_WRENCH, show(x[k])),
            );
        }
    }
    Ok(x)
}

/// A `[[load]]`: a force (N) on a line of action and a free moment (N·m),
/// fixed in the world or in `{b}`.
pub(super) fn build_load(r: &Resolver, l: &LoadFile, at: &str) -> Result<LoadModel, FieldError> {
    let frame = frame_of(l.frame.as_deref(), at)?;
    if l.force.is_none() && l.moment.is_none() {
        return field_err(at, "needs `force` (N) or `moment` (N·m), in `frame`");
    }
    if l.force.is_none() && l.point.is_some() {
        return field_err(format!("{at}.point"), "locates a force's line of action: give `force`, or remove `point`");
    }
    let force_n = wrench_part(r, &l.force, &format!("{at}.force"), "N")?;
    let moment_nm = wrench_part(r, &l.moment, &format!("{at}.moment"), "N·m")?;
    let point_m = l.point.as_ref().map(|p| r.point(p, &format!("{at}.point"))).transpose()?;
    Ok(LoadModel { name: l.name.clone(), force_n, point_m, moment_nm, frame })
}
