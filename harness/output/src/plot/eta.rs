//! The `eta` plots (`eta.svg`, `eta.png`) in the style of the paper's figures: `eta` against the motion
//! coordinate, one curve per parameter value, one panel per task; SVG and PNG.
//! Text uses the bundled DejaVu Sans (assets/fonts, free licence), so nothing
//! is looked up on the system.

use std::path::Path;

use grasp_metric::StatusKind;
use grasp_scene::{CaseResult, Scenario};
use plotters::prelude::*;

use super::png::{backend, register_font, write_png};
use crate::error::OutputError;

pub(crate) const PANEL_W: u32 = 520;
pub(crate) const PANEL_H: u32 = 400;

/// At most this many curves per task panel: a sweep of thousands of cases
/// draws this many, evenly spaced over the task's cases in the scenario's
/// order (the caption says how many of how many).
pub const MAX_CURVES_PER_TASK: usize = 12;

/// What a plot shows besides its curves: the title, the task panels (name,
/// unit of `eta`, how many cases the task has) and the motion coordinate's unit.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlotSpec {
    /// The scenario's name.
    pub title: String,
    /// One panel per task.
    pub tasks: Vec<PanelSpec>,
    /// The motion coordinate is an angle (drawn in degrees).
    pub degrees: bool,
    /// A timed motion (docs/timed-motions.md): `(s, t_s)` at every pose, the time
    /// along the profile, when every case has the same; the plot adds a row
    /// of panels with `eta` against the time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_of_s: Option<Vec<(f64, f64)>>,
}

/// The time (s) at motion coordinate `s` on a timed motion's `(s, t)` table,
/// linearly interpolated (exact at the poses), clamped to its ends.
fn time_at(table: &[(f64, f64)], s: f64) -> f64 {
    let Some(first) = table.first() else { return 0.0 };
    if s <= first.0 {
        return first.1;
    }
    for w in table.windows(2) {
        let ((s0, t0), (s1, t1)) = (w[0], w[1]);
        if s <= s1 {
            return if s1 > s0 { t0 + (t1 - t0) * (s - s0) / (s1 - s0) } else { t1 };
        }
    }
    table.last().map_or(0.0, |l| l.1)
}

/// One task's panel.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PanelSpec {
    /// The task's name.
    pub task: String,
    /// The unit of `eta` (N, N·m, ...).
    pub unit: String,
    /// The task's cases in the scenario (the curves drawn are at most [`MAX_CURVES_PER_TASK`] of them).
    pub cases: usize,
}

/// One curve: `eta` (`None`: not optimal, a gap) against the motion coordinate `s` (rad or m).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The case's index in the scenario.
    pub case: usize,
    /// The task's name.
    pub task: String,
    /// The legend's text (the swept parameters' values).
    pub label: String,
    /// `(s, eta)` per pose, in order.
    pub points: Vec<(f64, Option<f64>)>,
    /// The `s` of its `blocked` poses (contact modes from the motion).
    pub blocked: Vec<f64>,
}

impl Curve {
    /// The curve of a case (`case` its index in the scenario).
    pub fn of(case: usize, r: &CaseResult) -> Self {
        Self {
            case,
            task: r.task.clone(),
            label: curve_label(&r.task, &r.params),
            points: r.poses.iter().map(|p| (p.s, p.solution.eta())).collect(),
            blocked: r
                .poses
                .iter()
                .filter(|p| p.solution.status().kind() == StatusKind::Blocked)
                .map(|p| p.s)
                .collect(),
        }
    }
}

/// The legend's text of a case: its swept parameters, or the task's name.
pub fn curve_label(task: &str, params: &std::collections::BTreeMap<String, f64>) -> String {
    if params.is_empty() {
        task.to_string()
    } else {
        params.iter().map(|(k, v)| format!("{k} = {}", grasp_scene::format_value(*v))).collect::<Vec<_>>().join(", ")
    }
}

/// The cases a plot of the scenario draws (indices into `scenario.cases`, in
/// order): every case of a task that has at most [`MAX_CURVES_PER_TASK`],
/// else that many evenly spaced from its first to its last.
pub fn plotted_cases(scenario: &Scenario) -> Vec<usize> {
    let mut chosen = Vec::new();
    for t in 0..scenario.variants[0].tasks.len() {
        let of_task: Vec<usize> = (0..scenario.cases.len()).filter(|&c| scenario.cases[c].task == t).collect();
        let n = of_task.len();
        if n <= MAX_CURVES_PER_TASK {
            chosen.extend(of_task);
        } else {
            let k = MAX_CURVES_PER_TASK;
            chosen.extend((0..k).map(|j| of_task[j * (n - 1) / (k - 1)]));
        }
    }
    chosen.sort_unstable();
    chosen.dedup();
    chosen
}

/// The plot's title, panels and units for a scenario; the unit of each task
/// from its screws at every pose of the plotted cases.
pub fn plot_spec(scenario: &Scenario, degrees: bool) -> PlotSpec {
    let plotted = plotted_cases(scenario);
    let model0 = &scenario.variants[0];
    let tasks = (0..model0.tasks.len())
        .map(|t| {
            let mut pitches = Vec::new();
            for &c in plotted.iter().filter(|&&c| scenario.cases[c].task == t) {
                let model = &scenario.variants[scenario.cases[c].variant];
                let task = &model.tasks[t];
                pitches.extend(
                    scenario
                        .poses(scenario.cases[c].variant)
                        .iter()
                        .map(|p| grasp_scene::task_in_body(model, task, p).pitch),
                );
            }
            PanelSpec {
                task: model0.tasks[t].name.clone(),
                unit: grasp_metric::eta_unit_label(pitches),
                cases: scenario.cases.iter().filter(|c| c.task == t).count(),
            }
        })
        .collect();
    PlotSpec { title: scenario.name.clone(), tasks, degrees, time_of_s: time_table(scenario) }
}

/// The `(s, t)` table of a timed scenario whose variants all share it.
fn time_table(scenario: &Scenario) -> Option<Vec<(f64, f64)>> {
    let mut table: Option<Vec<(f64, f64)>> = None;
    for v in 0..scenario.variants.len() {
        let t: Option<Vec<(f64, f64)>> = scenario.poses(v).iter().map(|p| p.timing.map(|t| (p.s, t.t_s))).collect();
        let t = t?;
        match &table {
            Some(prev) if *prev != t => return None,
            Some(_) => {}
            None => table = Some(t),
        }
    }
    table
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    spec: &PlotSpec,
    curves: &[Curve],
) -> Result<(), OutputError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(backend)?;
    let rows = if spec.time_of_s.is_some() { 2 } else { 1 };
    let panels = root.split_evenly((rows, spec.tasks.len().max(1)));
    let degrees = spec.degrees;
    let x_s = |s: f64| if degrees { s.to_degrees() } else { s };
    let (top, bottom) = panels.split_at(spec.tasks.len().max(1));
    draw_row(top, spec, curves, &x_s, if degrees { "motion coordinate (deg)" } else { "motion coordinate (m)" })?;
    if let Some(table) = &spec.time_of_s {
        draw_row(bottom, spec, curves, &|s| time_at(table, s), "time along the profile (s)")?;
    }
    root.present().map_err(backend)?;
    Ok(())
}

/// One row of task panels, `eta` against `x_of(s)`.
fn draw_row<DB: DrawingBackend>(
    panels: &[DrawingArea<DB, plotters::coord::Shift>],
    spec: &PlotSpec,
    curves: &[Curve],
    x_of: &dyn Fn(f64) -> f64,
    x_desc: &str,
) -> Result<(), OutputError>
where
    DB::ErrorType: 'static,
{
    for (panel_spec, panel) in spec.tasks.iter().zip(panels.iter()) {
        let task = &panel_spec.task;
        let curves: Vec<&Curve> = curves.iter().filter(|r| &r.task == task).collect();
        let pts = curves.iter().flat_map(|r| r.points.iter().filter_map(|&(s, e)| e.map(|e| (x_of(s), e))));
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, -1.0, 1.0);
        }
        // the motion's whole range, where eta exists or not (a blocked end pose shows)
        for (s, _) in curves.iter().flat_map(|r| r.points.iter()) {
            x0 = x0.min(x_of(*s));
            x1 = x1.max(x_of(*s));
        }
        y0 = y0.min(0.0);
        let pad = ((y1 - y0) * 0.08).max(1e-3);
        let unit = &panel_spec.unit;
        let caption = if curves.len() < panel_spec.cases {
            format!("{} — task {task} ({} of {} cases)", spec.title, curves.len(), panel_spec.cases)
        } else {
            format!("{} — task {task}", spec.title)
        };
        let (x_span, y_span) = (x1.max(x0 + 1e-9) - x0, y1 - y0 + 2.0 * pad);
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))
            .map_err(backend)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(format!("eta, {unit}"))
            .x_label_formatter(&|v| tick_label(*v, x_span))
            .y_label_formatter(&|v| tick_label(*v, y_span))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(backend)?;
        chart.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.4))).map_err(backend)?;
        for (ci, r) in curves.iter().enumerate() {
            let color = Palette99::pick(ci).to_rgba();
            let label = r.label.clone();
            // infeasible poses break the curve
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut runs = Vec::new();
            for &(s, e) in &r.points {
                match e {
                    Some(e) => run.push((x_of(s), e)),
                    None if !run.is_empty() => runs.push(std::mem::take(&mut run)),
                    None => {}
                }
            }
            if !run.is_empty() {
                runs.push(run);
            }
            let n_points: usize = runs.iter().map(Vec::len).sum();
            let every = (n_points / MARKERS_PER_CURVE).max(1);
            // markers staggered per curve, so coincident curves stay visible
            let offset = (ci * every) / curves.len().max(1);
            let mut k_point = 0usize;
            for (k, run) in runs.into_iter().enumerate() {
                let marks: Vec<(f64, f64)> = run
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| (k_point + i) % every == offset % every)
                    .map(|(_, p)| *p)
                    .collect();
                k_point += run.len();
                let series = chart.draw_series(LineSeries::new(run, color.stroke_width(2))).map_err(backend)?;
                if k == 0 {
                    series.label(label.clone()).legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (18, 0)], color.stroke_width(2))
                            + marker(ci, (9, 0), color)
                    });
                }
                chart
                    .draw_series(marks.into_iter().map(|p| EmptyElement::at(p) + marker(ci, (0, 0), color)))
                    .map_err(backend)?;
            }
        }
        // blocked poses (contact modes from the motion): no eta, a cross on the zero line
        let blocked: Vec<(f64, f64)> = curves.iter().flat_map(|r| r.blocked.iter()).map(|s| (x_of(*s), 0.0)).collect();
        if !blocked.is_empty() {
            let red = RGBColor(200, 30, 30);
            chart
                .draw_series(blocked.into_iter().map(|p| Cross::new(p, 6, red.stroke_width(2))))
                .map_err(backend)?
                .label("blocked (no eta)")
                .legend(move |(x, y)| Cross::new((x + 9, y), 5, red.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(backend)?;
    }
    Ok(())
}

/// About this many markers on a curve.
const MARKERS_PER_CURVE: usize = 12;

/// The marker of curve `ci` at `at` (pixels from its anchor): a circle,
/// triangle, square or cross in turn, hollow on the second round, so that
/// curves drawn over each other stay told apart.
fn marker<DB: DrawingBackend>(ci: usize, at: (i32, i32), color: RGBAColor) -> DynElement<'static, DB, (i32, i32)> {
    let style = if (ci / 4).is_multiple_of(2) { color.filled() } else { color.stroke_width(2) };
    let (x, y) = at;
    match ci % 4 {
        0 => Circle::new(at, 4, style).into_dyn(),
        1 => TriangleMarker::new(at, 5, style).into_dyn(),
        2 => Rectangle::new([(x - 3, y - 3), (x + 3, y + 3)], style).into_dyn(),
        _ => Cross::new(at, 4, color.stroke_width(2)).into_dyn(),
    }
}

/// A tick label for an axis spanning `span`: as many decimals as ticks about
/// a tenth of the span apart need, and `0`, never `-0` (a tick a rounding
/// error below zero).
fn tick_label(v: f64, span: f64) -> String {
    let step = (span / 10.0).abs();
    let decimals = if step.is_finite() && step > 0.0 { (-step.log10().floor()).clamp(0.0, 12.0) as usize } else { 3 };
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|c| c == b'0' || c == b'.') => rest.to_string(),
        _ => s,
    }
}

/// Writes `eta.svg` and `eta.png` into `dir`.
pub fn write_plots(dir: &Path, spec: &PlotSpec, curves: &[Curve]) -> Result<(), OutputError> {
    register_font();
    let n = spec.tasks.len().max(1) as u32;
    let rows = if spec.time_of_s.is_some() { 2 } else { 1 };
    let size = (PANEL_W * n, PANEL_H * rows);
    let mut svg = String::new();
    draw(SVGBackend::with_string(&mut svg, size).into_drawing_area(), spec, curves)?;
    grasp_io::write_file(&dir.join("eta.svg"), svg.as_bytes())?;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    draw(BitMapBackend::with_buffer(&mut buf, size).into_drawing_area(), spec, curves)?;
    write_png(&dir.join("eta.png"), size, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zero_tick_never_prints_minus_zero() {
        assert_eq!(tick_label(-0.0, 1.0), "0.0");
        assert_eq!(tick_label(-1e-17, 0.4), "0.00");
        assert_eq!(tick_label(-4e-4, 20.0), "0");
        assert_eq!(tick_label(-0.2, 1.0), "-0.2");
        assert_eq!(tick_label(0.15, 0.5), "0.15");
        assert_eq!(tick_label(-2.5, 60.0), "-2");
        for span in [1e-6, 1e-3, 0.37, 1.0, 15.0, 1e4] {
            for k in -20..=20 {
                let t = tick_label(f64::from(k) * span / 10.0 - 1e-15, span);
                assert!(!t.starts_with("-0") || t.bytes().any(|c| (b'1'..=b'9').contains(&c)), "{t}");
            }
        }
    }

    #[test]
    fn the_eta_axis_names_the_unit_of_the_task() {
        use grasp_metric::Pitch;
        assert_eq!(grasp_metric::eta_unit_label([Pitch::Infinite, Pitch::Infinite]), "N·m");
        assert_eq!(grasp_metric::eta_unit_label([Pitch::Finite(0.0)]), "N");
        assert_eq!(grasp_metric::eta_unit_label([Pitch::Finite(-0.0), Pitch::Finite(0.0)]), "N");
        assert_eq!(grasp_metric::eta_unit_label([Pitch::Finite(0.01)]), "N (wrench along a screw of pitch 0.01 m)");
        assert_eq!(
            grasp_metric::eta_unit_label([Pitch::Finite(-0.005), Pitch::Finite(-0.02), Pitch::Finite(-0.01)]),
            "N (wrench along a screw of pitch -0.02 to -0.005 m)"
        );
        assert!(
            grasp_metric::eta_unit_label([Pitch::Infinite, Pitch::Finite(0.0)]).contains("changes along the motion")
        );
    }

    #[test]
    fn a_force_task_from_a_translation_is_labelled_in_newtons() {
        // the drawer's `pull` has no pitch of its own: from its translation it is a force (was labelled N·m)
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/drawer.toml");
        let scenario = Scenario::load(&path).unwrap();
        let model = &scenario.variants[0];
        let pitches = scenario
            .poses(0)
            .iter()
            .map(|p| grasp_scene::task_in_body(model, &model.tasks[0], p).pitch)
            .collect::<Vec<_>>();
        assert_eq!(grasp_metric::eta_unit_label(pitches), "N");
    }

    const TWO_EQUAL_CURVES: &str = r#"
[parameters]
x_c = [0.05]
unused = [1.0, 2.0]
[object]
mass = 0.3
weight_neglected = true
shape = { type = "box", size = [0.2, 0.04, 0.03], center = [0.1, 0.0, 0.0] }
[[finger]]
name = "c1"
at = ["x_c", 0.02, 0.0]
approach = [0.0, -1.0, 0.0]
tangent = [1.0, 0.0, 0.0]
model = "sfce"
mu = 0.2
e = [1.0, 1.0, 0.03]
fn_max = 20.0
[[support]]
name = "hinge"
type = "hinge"
axis = [0.0, 0.0, 1.0]
stiffness = 0.6
[[motion]]
axis = [0.0, 0.0, -1.0]
angle_deg = 10.0
steps = 24
[[task]]
name = "turn"
"#;

    #[test]
    fn coincident_curves_stay_visible_through_their_markers() {
        register_font();
        let scenario = Scenario::parse(TWO_EQUAL_CURVES, std::path::Path::new("equal.toml")).unwrap();
        let results = grasp_scene::evaluate_cases(&scenario, &grasp_metric::MetricSettings::default()).unwrap();
        assert_eq!(results.len(), 2);
        let etas = |r: &CaseResult| r.poses.iter().map(|p| p.solution.eta().unwrap()).collect::<Vec<_>>();
        assert_eq!(etas(&results[0]), etas(&results[1]), "the two curves coincide");
        let mut svg = String::new();
        let curves: Vec<Curve> = results.iter().enumerate().map(|(c, r)| Curve::of(c, r)).collect();
        let spec = plot_spec(&scenario, true);
        draw(SVGBackend::with_string(&mut svg, (PANEL_W, PANEL_H)).into_drawing_area(), &spec, &curves).unwrap();
        // the first curve's circles and the second's triangles, at staggered poses: both drawn, neither hidden
        let circles = svg.matches("<circle").count();
        let triangles = svg.matches("<polygon").count();
        assert!(circles >= MARKERS_PER_CURVE, "{circles} circles");
        assert!(triangles >= MARKERS_PER_CURVE, "{triangles} triangles");
        // a moment task, and no tick reads -0
        assert!(svg.contains("eta, N·m"), "the y label names the unit");
        assert!(!svg.contains(">-0<") && !svg.contains(">-0.0"), "a tick reads -0");
    }

    #[test]
    fn a_timed_motion_adds_a_row_against_the_profile_s_time() {
        register_font();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/door_handle_timed.toml");
        let scenario = Scenario::load(&path).unwrap();
        let spec = plot_spec(&scenario, true);
        let table = spec.time_of_s.clone().expect("a timed motion has its time table");
        // 61 poses, 0.25 s rest to rest; a quarter of the time accelerating over 10 of the 60 degrees
        assert_eq!(table.len(), 61);
        assert!((table[60].1 - 0.25).abs() < 1e-12 && table[0].1 == 0.0);
        assert!((time_at(&table, table[10].0) - 0.0625).abs() < 1e-12);
        assert!((time_at(&table, 0.5 * (table[20].0 + table[21].0)) - 0.5 * (table[20].1 + table[21].1)).abs() < 1e-12);
        let results = grasp_scene::evaluate_cases(&scenario, &grasp_metric::MetricSettings::default()).unwrap();
        let curves: Vec<Curve> = results.iter().enumerate().map(|(c, r)| Curve::of(c, r)).collect();
        let mut svg = String::new();
        draw(SVGBackend::with_string(&mut svg, (PANEL_W, 2 * PANEL_H)).into_drawing_area(), &spec, &curves).unwrap();
        assert!(svg.contains("time along the profile (s)") && svg.contains("motion coordinate (deg)"));
        // a quasi-static motion has no time row
        let quasi = Scenario::load(&path.with_file_name("door_handle.toml")).unwrap();
        assert!(plot_spec(&quasi, true).time_of_s.is_none());
    }

    #[test]
    fn the_four_marker_shapes_alternate_filled_and_hollow() {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (200, 50)).into_drawing_area();
            for ci in 0..8 {
                root.draw(&(EmptyElement::at((20 * ci as i32 + 10, 25)) + marker(ci, (0, 0), RED.to_rgba()))).unwrap();
            }
            root.present().unwrap();
        }
        assert_eq!(svg.matches("<circle").count(), 2, "{svg}");
        assert_eq!(svg.matches("<polygon").count(), 2, "{svg}");
        assert!(svg.matches("<rect").count() >= 2, "{svg}");
    }
}
