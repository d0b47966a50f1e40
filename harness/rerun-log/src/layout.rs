//! The default blueprint of a run: per case a tab with the model over its simulation check, the `eta` curves over the verdicts.

use grasp_record::RunRecord;
use rerun::blueprint::components::{ContainerKind, Corner2D, Eye3DKind, LinkAxis, PanelState, PlayState};
use rerun::external::re_sdk_types::blueprint::archetypes as bp;

use crate::blueprint::{Layout, Node, View};
use crate::style::{case_part, f3};
use crate::timeline::{MotionAxis, POSES_PER_SECOND};
use crate::view::CaseView;

/// The default layout (see the crate's notes): per case a tab (the model over the simulation
/// check), the `eta` curves over the verdict log and the scenario's text, the time panel.
pub(crate) fn layout(record: &RunRecord) -> Layout {
    let axis = MotionAxis::of(record);
    let mut tabs = Vec::new();
    for case in &record.cases {
        let Some(scene) = record.scenario.variants.get(case.variant) else { continue };
        let v = CaseView::of(scene, case);
        let origin = format!("world/{}", case_part(&case.id));
        let eye = bp::EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position(f3(v.eye))
            .with_look_target(f3(v.target))
            .with_eye_up([0.0f32, 0.0, 1.0]);
        let grid = bp::LineGrid3D::new().with_spacing((0.1 * v.scale.size_m) as f32);
        let model = View::new("3D", format!("{}: the model at the pose", case.id), origin.clone())
            .with_contents(["+ $origin/**", "- $origin/sim/**"])
            .with_property("EyeControls3D", &eye)
            .with_property("LineGrid3D", &grid);
        let sim = View::new("3D", format!("{}: the pose's simulation check", case.id), origin.clone())
            .with_contents(["+ $origin/sim/**", "+ $origin/supports/**"])
            .with_property("EyeControls3D", &eye)
            .with_property("LineGrid3D", &grid);
        tabs.push(Node::container(
            ContainerKind::Vertical,
            case.id.clone(),
            vec![Node::View(model), Node::View(sim)],
            vec![3.0, 2.0],
        ));
    }
    let x = format!("s ({})", axis.unit);
    let (first, last) = record
        .cases
        .first()
        .map_or((0, 1), |c| (c.poses.first().map_or(0, |p| axis.at(p.s)), c.poses.last().map_or(1, |p| axis.at(p.s))));
    let (lo, hi) = (first.min(last), first.max(last));
    let pad = ((hi - lo) / 50).max(1);
    let range = rerun::datatypes::TimeRange {
        start: rerun::datatypes::TimeRangeBoundary::Absolute((lo - pad).into()),
        end: rerun::datatypes::TimeRangeBoundary::Absolute((hi + pad).into()),
    };
    let etas = record.cases.iter().flat_map(|c| c.poses.iter().filter_map(|p| p.solution.eta));
    let (e_lo, e_hi) = etas.fold((0.0f64, 0.0f64), |(a, b), e| (a.min(e), b.max(e)));
    let span = (e_hi - e_lo).max(1e-3);
    let unit = record.eta_unit();
    let series = 1 + record.cases.iter().map(|c| 1 + usize::from(c.simulation.is_some())).sum::<usize>();
    let legend_room = (0.09 * series as f64).max(0.6);
    let plot = View::new("TimeSeries", format!("eta ({unit}) over {x}"), "eta")
        .with_property(
            "TimeAxis",
            &bp::TimeAxis::new()
                .with_link(LinkAxis::Independent)
                .with_view_range(rerun::blueprint::components::TimeRange(range)),
        )
        // room at the top for the legend, so that it covers no curve: a line of it per series
        // (a case's curve, its simulation's marks, the eta = 0 line)
        .with_property("ScalarAxis", &bp::ScalarAxis::new().with_range([e_lo - 0.05 * span, e_hi + legend_room * span]))
        .with_property("PlotLegend", &bp::PlotLegend::new().with_corner(Corner2D::RightTop));
    use rerun::blueprint::datatypes::{TextLogColumn, TextLogColumnKind, TimelineColumn};
    let columns = bp::TextLogColumns::new()
        .with_timeline_columns([TimelineColumn { visible: true.into(), timeline: axis.timeline.into() }])
        .with_text_log_columns([
            TextLogColumn { visible: false.into(), kind: TextLogColumnKind::EntityPath },
            TextLogColumn { visible: true.into(), kind: TextLogColumnKind::LogLevel },
            TextLogColumn { visible: true.into(), kind: TextLogColumnKind::Body },
        ]);
    let log =
        View::new("TextLog", "verdicts: non-passes and rollouts", "verdicts").with_property("TextLogColumns", &columns);
    let mut right = vec![Node::View(plot), Node::View(log)];
    let mut shares = vec![3.0, 2.0];
    if record.scenario.description.is_some() {
        right.push(Node::View(View::new("TextDocument", format!("scenario {}", record.scenario.name), "scenario")));
        shares.push(1.2);
    }
    let root = Node::container(
        ContainerKind::Horizontal,
        record.scenario.name.clone(),
        vec![
            Node::container(ContainerKind::Tabs, "cases", tabs, Vec::new()),
            Node::container(ContainerKind::Vertical, "eta and verdicts", right, shares),
        ],
        vec![3.0, 2.0],
    );
    let time_panel = bp::TimePanelBlueprint::new()
        .with_state(PanelState::Collapsed)
        .with_timeline(axis.timeline)
        .with_play_state(PlayState::Paused)
        .with_fps(POSES_PER_SECOND * axis.units_per_pose(record));
    Layout { root, blueprint_panel: PanelState::Expanded, selection_panel: PanelState::Collapsed, time_panel }
}
