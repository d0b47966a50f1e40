//! Plots in the style of the paper's figures: `eta` against the motion
//! coordinate, one curve per parameter value, one panel per task; SVG and PNG.
//! Text uses the bundled DejaVu Sans (assets/fonts, free licence), so nothing
//! is looked up on the system.

use std::path::Path;

use anyhow::Context;
use grasp_metric::{Pitch, StatusKind};
use grasp_scene::{CaseResult, Scenario};
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font once (plots of every command use it).
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PANEL_W: u32 = 520;
const PANEL_H: u32 = 400;

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    scenario: &Scenario,
    results: &[CaseResult],
    degrees: bool,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let tasks: Vec<String> = scenario.variants[0].tasks.iter().map(|t| t.name.clone()).collect();
    let panels = root.split_evenly((1, tasks.len().max(1)));
    let x_of = |s: f64| if degrees { s.to_degrees() } else { s };
    for (task, panel) in tasks.iter().zip(panels.iter()) {
        let curves: Vec<&CaseResult> = results.iter().filter(|r| &r.task == task).collect();
        let pts = curves.iter().flat_map(|r| r.poses.iter().filter_map(|p| p.solution.eta().map(|e| (x_of(p.s), e))));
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
        for p in curves.iter().flat_map(|r| r.poses.iter()) {
            x0 = x0.min(x_of(p.s));
            x1 = x1.max(x_of(p.s));
        }
        y0 = y0.min(0.0);
        let pad = ((y1 - y0) * 0.08).max(1e-3);
        let unit = eta_unit(curves.iter().flat_map(|r| r.poses.iter().map(|p| p.problem.task.pitch)));
        let (x_span, y_span) = (x1.max(x0 + 1e-9) - x0, y1 - y0 + 2.0 * pad);
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{} — task {task}", scenario.name), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        chart
            .configure_mesh()
            .x_desc(if degrees { "motion coordinate (deg)" } else { "motion coordinate (m)" })
            .y_desc(format!("eta, {unit}"))
            .x_label_formatter(&|v| tick_label(*v, x_span))
            .y_label_formatter(&|v| tick_label(*v, y_span))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        chart
            .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.4)))
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        for (ci, r) in curves.iter().enumerate() {
            let color = Palette99::pick(ci).to_rgba();
            let label = if r.params.is_empty() {
                task.clone()
            } else {
                r.params
                    .iter()
                    .map(|(k, v)| format!("{k} = {}", grasp_scene::format_value(*v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            // infeasible poses break the curve
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut runs = Vec::new();
            for p in &r.poses {
                match p.solution.eta() {
                    Some(e) => run.push((x_of(p.s), e)),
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
                let series = chart
                    .draw_series(LineSeries::new(run, color.stroke_width(2)))
                    .map_err(|e| anyhow::anyhow!("{e:?}"))?;
                if k == 0 {
                    series.label(label.clone()).legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (18, 0)], color.stroke_width(2))
                            + marker(ci, (9, 0), color)
                    });
                }
                chart
                    .draw_series(marks.into_iter().map(|p| EmptyElement::at(p) + marker(ci, (0, 0), color)))
                    .map_err(|e| anyhow::anyhow!("{e:?}"))?;
            }
        }
        // blocked poses (contact modes from the motion): no eta, a cross on the zero line
        let blocked: Vec<(f64, f64)> = curves
            .iter()
            .flat_map(|r| r.poses.iter())
            .filter(|p| p.solution.status().kind() == StatusKind::Blocked)
            .map(|p| (x_of(p.s), 0.0))
            .collect();
        if !blocked.is_empty() {
            let red = RGBColor(200, 30, 30);
            chart
                .draw_series(blocked.into_iter().map(|p| Cross::new(p, 6, red.stroke_width(2))))
                .map_err(|e| anyhow::anyhow!("{e:?}"))?
                .label("blocked (no eta)")
                .legend(move |(x, y)| Cross::new((x + 9, y), 5, red.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    }
    root.present().map_err(|e| anyhow::anyhow!("{e:?}"))?;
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

/// The unit of `eta` for a task whose screws (at every pose) have these
/// pitches: N for a force (pitch 0), N·m for a pure moment (pitch inf), and
/// N along a screw of finite pitch `h` (the force; the moment is `h` times it).
fn eta_unit(pitches: impl IntoIterator<Item = Pitch>) -> String {
    let (mut moment, mut finite) = (false, Vec::<f64>::new());
    for p in pitches {
        match p {
            Pitch::Infinite => moment = true,
            Pitch::Finite(h) if !finite.contains(&h) => finite.push(h),
            Pitch::Finite(_) => {}
        }
    }
    finite.sort_by(f64::total_cmp);
    let show = |h: f64| grasp_scene::format_value(if h == 0.0 { 0.0 } else { h });
    match (moment, finite.as_slice()) {
        (true, []) => "N·m".into(),
        (false, [] | [0.0]) => "N".into(),
        (false, [h]) => format!("N (wrench along a screw of pitch {} m)", show(*h)),
        (false, [lo, .., hi]) if !finite.contains(&0.0) => {
            format!("N (wrench along a screw of pitch {} to {} m)", show(*lo), show(*hi))
        }
        _ => "N or N·m (the task changes along the motion)".into(),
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
pub fn write_plots(dir: &Path, scenario: &Scenario, results: &[CaseResult], degrees: bool) -> anyhow::Result<()> {
    register_font();
    let n = scenario.variants[0].tasks.len().max(1) as u32;
    let size = (PANEL_W * n, PANEL_H);
    let svg = dir.join("eta.svg");
    draw(SVGBackend::new(&svg, size).into_drawing_area(), scenario, results, degrees).context("drawing eta.svg")?;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    draw(BitMapBackend::with_buffer(&mut buf, size).into_drawing_area(), scenario, results, degrees)
        .context("drawing eta.png")?;
    write_png(&dir.join("eta.png"), size, &buf)
}

/// Writes an RGB buffer drawn by plotters' bitmap backend as a PNG file.
pub(crate) fn write_png(path: &Path, size: (u32, u32), rgb: &[u8]) -> anyhow::Result<()> {
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::FilterType::Paeth);
    enc.write_header()?.write_image_data(rgb)?;
    Ok(())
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
        assert_eq!(eta_unit([Pitch::Infinite, Pitch::Infinite]), "N·m");
        assert_eq!(eta_unit([Pitch::Finite(0.0)]), "N");
        assert_eq!(eta_unit([Pitch::Finite(-0.0), Pitch::Finite(0.0)]), "N");
        assert_eq!(eta_unit([Pitch::Finite(0.01)]), "N (wrench along a screw of pitch 0.01 m)");
        assert_eq!(
            eta_unit([Pitch::Finite(-0.005), Pitch::Finite(-0.02), Pitch::Finite(-0.01)]),
            "N (wrench along a screw of pitch -0.02 to -0.005 m)"
        );
        assert!(eta_unit([Pitch::Infinite, Pitch::Finite(0.0)]).contains("changes along the motion"));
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
        assert_eq!(eta_unit(pitches), "N");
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
        draw(SVGBackend::with_string(&mut svg, (PANEL_W, PANEL_H)).into_drawing_area(), &scenario, &results, true)
            .unwrap();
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
