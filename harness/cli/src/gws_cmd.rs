//! `harness gws SCENARIO --case ID --pose INDEX [--axes fx,fz,ty] [--directions N] [--slice AXIS=VALUE] [--out DIR]`:
//! the boundary of the grasp wrench space at one pose (grasp-pipeline's
//! `gws`), written with its plots and recordings by grasp-output to
//! `OUT/<scenario>/gws/<case>_pose<K>_<axes>[_<slice>]/`.

use grasp_io::outln;
use grasp_pipeline::gws::{gws_boundary, GwsMethod, GwsRequest};
use grasp_scene::Scenario;

use crate::args::GwsArgs;
use crate::exit;

/// `harness gws`.
pub fn run(a: &GwsArgs) -> anyhow::Result<u8> {
    let request = GwsRequest::parse(&a.case, a.pose, a.axes.as_deref(), a.directions, a.slice.as_deref())?;
    let scenario = Scenario::load(&a.scenario)?;
    let b = gws_boundary(&scenario, &request)?;
    let dir = grasp_output::gws::write_gws(&a.out.out, &scenario, &b, !a.no_log)?;
    outln!(
        "{} case {} pose {} (s = {:.4}): grasp wrench space in ({})",
        b.scenario,
        b.case,
        b.pose,
        b.s,
        b.axes.join(", ")
    )?;
    if let Some(note) = &b.axes_note {
        outln!("axes: {note}")?;
    }
    if let Some(s) = &b.slice {
        outln!("slice: {} = {}", s.axis, s.value)?;
    }
    if b.empty {
        outln!(
            "empty: no admissible contact forces produce any wrench of this subspace (the object cannot be held here)"
        )?;
    } else {
        outln!(
            "method: {}; {} boundary points from {} directions in {:.3} s (with verification {:.3} s)",
            serde_json::to_value(b.method)?.as_str().unwrap_or_default(),
            b.points,
            b.directions,
            b.solve_s,
            b.total_s
        )?;
        if b.unbounded_directions > 0 {
            outln!("unbounded in {} directions (skipped)", b.unbounded_directions)?;
        }
        outln!(
            "verified: {}/{} inside at 0.999, {}/{} outside at 1.001",
            b.verified.inside,
            b.points,
            b.verified.outside,
            b.points
        )?;
        for t in &b.tasks {
            let eta = t.eta.map_or(format!("none ({})", t.eta_status.as_str()), |e| format!("{e:.6}"));
            let value = match b.method {
                GwsMethod::SupportFunction => "support value (the origin is outside the set: not eta)",
                _ => "ray length",
            };
            outln!("task {}: eta = {eta}; boundary at {:?}, {value} {:.6}", t.task, t.wrench, t.boundary_value)?;
        }
    }
    outln!("wrote {}", dir.display())?;
    Ok(if b.verified_ok() { exit::OK } else { exit::CHECK_FAILED })
}
