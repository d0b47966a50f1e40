//! The placement map of `harness plan` as a Rerun recording (`map.rrd`),
//! static (there is no timeline), from the same [`PlanMap`] as `map.mcap`:
//!
//! | path | what |
//! | --- | --- |
//! | `__properties/plan` | `scenario`, `variant`, `candidates`, `harness_version` (text) |
//! | `plan` | `ViewCoordinates` right-handed, z up (`{b}` at the start of the motion) |
//! | `plan/object/shape/<i>` | the object's shapes, translucent, as `run.rrd` draws them |
//! | `plan/<task>/candidates` | `Points3D`: every candidate's fingertips, coloured by the task's `eta*` on `map.png`'s colour map (viridis, the task's smallest to largest `eta*`), grey without one (infeasible, off the surface); radii a third of the sampling's spacing |
//! | `plan/<task>/best` | `Points3D`: the best `K` fingertips, larger, red |
//! | `plan/<task>/best/labels` | `Points3D`: `#1 s12: eta* = 3.45 N·m` at the tail of the first fingertip's arrow (the best, and the next ones clear of those labelled: ties sit side by side) |
//! | `plan/<task>/best/approach` | `Arrows3D`: along each best fingertip's approach, ending at its contact |
//! | `plan/<task>/scale` | `Points3D`: the colour scale as a row of points below the object; `/ends` labelled with the smallest and largest `eta*` and the unit |
//! | `description` | `TextDocument`: the scenario, variant, per task the scale (min, max, unit), the status counts and the best |
//!
//! The blueprint: the text beside one 3D view per task (the object and the
//! task's entities), the camera on the object from above and aside.

use std::path::{Path, PathBuf};

use grasp_record::drawing::fmt3;
use grasp_record::{best_label, PlanMap};
use rerun::blueprint::components::{ContainerKind, Eye3DKind, PanelState};
use rerun::external::re_sdk_types::blueprint::archetypes as bp;
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::blueprint::{Layout, Node, View};
use crate::{RerunError, APPLICATION_ID, HARNESS_VERSION};

/// File name of the placement map's recording in `OUT/<scenario>/plan/`.
pub const PLAN_RRD_FILE_NAME: &str = "map.rrd";

/// An entity path's part from a task name.
fn part(name: &str) -> String {
    crate::case_part(name)
}

fn f3(p: [f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

fn description(m: &PlanMap) -> String {
    let mut d = format!(
        "# Where to grasp: {}\n\n{}{} candidates; each fingertip a point in `{{b}}` at the start of the motion, coloured by the task's `eta*` over the whole motion (viridis: dark purple the smallest, yellow the largest; grey: no `eta*`, infeasible or off the surface). The best are red, larger, with an arrow along the approach.\n\n",
        m.scenario,
        if m.variant.is_empty() { String::new() } else { format!("Variant `{}`. ", m.variant) },
        m.candidates.len()
    );
    for (t, task) in m.tasks.iter().enumerate() {
        let without = m.candidates.iter().filter(|c| c.etas.get(t).copied().flatten().is_none()).count();
        d.push_str(&format!("## Task {}\n\n", task.name));
        match task.eta_range {
            Some((lo, hi)) => d.push_str(&format!(
                "- colour scale: `eta*` from {} {} (purple) to {} {} (yellow)\n",
                fmt3(lo),
                task.unit,
                fmt3(hi),
                task.unit
            )),
            None => d.push_str("- no candidate has an `eta*`\n"),
        }
        d.push_str(&format!("- without an `eta*` (grey): {without}\n"));
        for b in &task.best {
            d.push_str(&format!("- {}\n", best_label(b, &task.unit)));
        }
        d.push('\n');
    }
    d
}

fn layout(m: &PlanMap) -> Layout {
    let b = grasp_record::drawing::shapes_bounds(&m.shapes)
        .unwrap_or(grasp_record::drawing::Bounds { min: [-0.5; 3], max: [0.5; 3] });
    let bar = m.colour_bar(2);
    let lo: [f64; 3] = std::array::from_fn(|k| b.min[k].min(bar[0][k]).min(bar[1][k]));
    let hi: [f64; 3] = std::array::from_fn(|k| b.max[k].max(bar[0][k]).max(bar[1][k]));
    let centre: [f32; 3] = std::array::from_fn(|k| (0.5 * (lo[k] + hi[k])) as f32);
    let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() as f32;
    // from +y (above the top face), a little from -x... a three-quarter view from the side and above
    let dir = [0.35f32, -0.75, 0.75];
    let n = dir.iter().map(|x| x * x).sum::<f32>().sqrt();
    let d = 1.05 * diag;
    let eye = bp::EyeControls3D::new()
        .with_kind(Eye3DKind::Orbital)
        .with_position(std::array::from_fn::<f32, 3, _>(|k| centre[k] + d * dir[k] / n))
        .with_look_target(centre)
        .with_eye_up([0.0f32, 0.0, 1.0]);
    let views: Vec<Node> = m
        .tasks
        .iter()
        .map(|t| {
            Node::View(
                View::new("3D", format!("{}: eta* of {} ({})", m.scenario, t.name, t.unit), "plan")
                    .with_contents(["plan/object/**".to_string(), format!("plan/{}/**", part(&t.name))])
                    .with_property("EyeControls3D", &eye)
                    .with_property("LineGrid3D", &bp::LineGrid3D::new().with_visible(false)),
            )
        })
        .collect();
    let n_views = views.len().max(1);
    let tasks = Node::container(ContainerKind::Vertical, "tasks", views, vec![1.0; n_views]);
    let text = View::new("TextDocument", "scale and best", "description");
    Layout {
        root: Node::container(
            ContainerKind::Horizontal,
            format!("{} plan", m.scenario),
            vec![Node::View(text), tasks],
            vec![1.0, 2.6],
        ),
        blueprint_panel: PanelState::Collapsed,
        selection_panel: PanelState::Collapsed,
        time_panel: bp::TimePanelBlueprint::new().with_state(PanelState::Hidden),
    }
}

const OBJECT: [u8; 4] = [150, 150, 165, 90];
const BEST: [u8; 4] = [220, 30, 30, 255];
const SCALE_LABEL: [u8; 4] = [235, 235, 235, 255];

fn log(rec: &RecordingStream, m: &PlanMap) -> Result<(), RerunError> {
    let c = |[r, g, b, a]: [u8; 4]| rerun::Color::from_unmultiplied_rgba(r, g, b, a);
    let ui = rerun::components::Radius::new_ui_points;
    rec.log_static("plan", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    rec.log_static("description", &rerun::TextDocument::from_markdown(description(m)))?;
    let size = m.size_m();
    crate::shapes::log_shapes(rec, true, "plan/object/shape", &m.shapes, OBJECT, size)?;
    let r = m.point_radius_m() as f32;
    let bar = m.colour_bar(32);
    for (t, task) in m.tasks.iter().enumerate() {
        let base = format!("plan/{}", part(&task.name));
        let mut pts = Vec::new();
        let mut colours = Vec::new();
        // grey first, so the coloured ones are drawn over them where they meet
        for grey in [true, false] {
            for cand in &m.candidates {
                let eta = cand.etas.get(t).copied().flatten();
                if eta.is_none() != grey {
                    continue;
                }
                let [r_, g, b] = task.rgb(eta);
                for p in &cand.points_m {
                    pts.push(f3(*p));
                    colours.push(c([r_, g, b, 255]));
                }
            }
        }
        rec.log_static(format!("{base}/candidates"), &rerun::Points3D::new(pts).with_colors(colours).with_radii([r]))?;
        let mut best_pts = Vec::new();
        let mut best_labels = Vec::new();
        let mut label_at = Vec::new();
        let mut origins = Vec::new();
        let mut vectors = Vec::new();
        let len = 0.1 * size;
        let labelled = task.labelled(grasp_record::LABELS_APART * size);
        for (b, show) in task.best.iter().zip(labelled) {
            for (i, (p, a)) in b.contacts_m.iter().zip(&b.approaches).enumerate() {
                best_pts.push(f3(*p));
                let tail = f3(std::array::from_fn(|k| p[k] - len * a[k]));
                // one label per placement, at its arrow's tail (outside the object), not over
                // another's (the text lists them all)
                if i == 0 && show {
                    label_at.push(tail);
                    best_labels.push(best_label(b, &task.unit));
                }
                origins.push(tail);
                vectors.push(f3(std::array::from_fn(|k| len * a[k])));
            }
        }
        let radii: Vec<f32> = task
            .best
            .iter()
            .flat_map(|b| std::iter::repeat_n(if b.rank == 1 { 2.5 * r } else { 1.6 * r }, b.contacts_m.len()))
            .collect();
        rec.log_static(
            format!("{base}/best"),
            &rerun::Points3D::new(best_pts).with_radii(radii).with_colors([c(BEST)]),
        )?;
        rec.log_static(
            format!("{base}/best/labels"),
            &rerun::Points3D::new(label_at)
                .with_radii([0.5 * r])
                .with_colors([c(SCALE_LABEL)])
                .with_labels(best_labels)
                .with_show_labels(true),
        )?;
        rec.log_static(
            format!("{base}/best/approach"),
            &rerun::Arrows3D::from_vectors(vectors).with_origins(origins).with_colors([c(BEST)]).with_radii([ui(1.5)]),
        )?;
        if let Some((lo, hi)) = task.eta_range {
            let n = bar.len();
            let colours: Vec<rerun::Color> = (0..n)
                .map(|i| {
                    let [r_, g, b] = grasp_record::viridis(i as f64 / (n - 1) as f64);
                    c([r_, g, b, 255])
                })
                .collect();
            rec.log_static(
                format!("{base}/scale"),
                &rerun::Points3D::new(bar.iter().map(|p| f3(*p))).with_colors(colours).with_radii([1.5 * r]),
            )?;
            // the ends' labels in one light colour (a label takes its point's: dark purple is unreadable)
            rec.log_static(
                format!("{base}/scale/ends"),
                &rerun::Points3D::new([f3(bar[0]), f3(bar[n - 1])])
                    .with_colors([c(SCALE_LABEL)])
                    .with_radii([0.5 * r])
                    .with_labels([
                        format!("{}: eta* = {} {} (purple)", task.name, fmt3(lo), task.unit),
                        format!("eta* = {} {} (yellow)", fmt3(hi), task.unit),
                    ])
                    .with_show_labels(true),
            )?;
        }
    }
    Ok(())
}

/// Writes `dir/map.rrd` whole or not at all. Returns its path.
pub fn write_plan_rrd(dir: &Path, m: &PlanMap) -> Result<PathBuf, RerunError> {
    use rerun::components::Text;
    let name = if m.variant.is_empty() {
        format!("{} plan", m.scenario)
    } else {
        format!("{} plan {}", m.scenario, m.variant)
    };
    let builder = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(crate::stream::unique_id(&format!("{}-plan", crate::case_part(&m.scenario)), 0))
        // a fixed recording id switches the properties (the name) off: on again
        .send_properties(true)
        .recording_name(name.clone());
    crate::save::save_rrd(&dir.join(PLAN_RRD_FILE_NAME), builder, |rec| {
        rec.send_property(
            "plan",
            &rerun::AnyValues::default()
                .with_component::<Text>("scenario", [m.scenario.clone()])
                .with_component::<Text>("variant", [m.variant.clone()])
                .with_component::<Text>("candidates", [m.candidates.len().to_string()])
                .with_component::<Text>("harness_version", [HARNESS_VERSION.to_string()]),
        )?;
        crate::blueprint::send(rec, &layout(m), &name)?;
        log(rec, m)
    })
}
