//! `map.png` of `harness plan`: per task, the sampled surface points (the
//! first moved finger's contact) seen along the axis of `{b}` the points
//! spread least on, coloured by `eta*` (a colour bar with the task's unit),
//! candidates without an `eta*` (infeasible, off the surface) in grey, the
//! best placement ringed.

use std::path::Path;

use grasp_plan::Ranking;
use grasp_scene::Scenario;
use nalgebra::Vector3;
use plotters::prelude::*;

use super::png::{backend, register_font, write_png};
use crate::error::OutputError;

const PANEL_W: u32 = 640;
const PANEL_H: u32 = 440;

/// Viridis at `u` in [0, 1]: [`grasp_record::viridis`], the recordings' colour map too.
#[must_use]
pub fn viridis(u: f64) -> RGBColor {
    let [r, g, b] = grasp_record::viridis(u);
    RGBColor(r, g, b)
}

/// The unit of each task's `eta*` (`N`, `N·m`), as the plots name it.
#[must_use]
pub fn task_units(scenario: &Scenario, tasks: &[String]) -> Vec<String> {
    let spec = super::eta::plot_spec(scenario, false);
    tasks
        .iter()
        .map(|t| spec.tasks.iter().find(|p| &p.task == t).map_or("N or N·m".into(), |p| p.unit.clone()))
        .collect()
}

/// Writes `map.png`.
pub fn write_map_png(
    path: &Path,
    scenario: &Scenario,
    variant: usize,
    tasks: &[String],
    points: &[(Vector3<f64>, Vec<Option<f64>>)],
    ranking: &Ranking,
) -> Result<(), OutputError> {
    register_font();
    let units = task_units(scenario, tasks);
    let _ = variant;
    // the two axes of {b} the points spread most along
    let spread = |k: usize| {
        let (lo, hi) =
            points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (p, _)| (lo.min(p[k]), hi.max(p[k])));
        if lo.is_finite() {
            hi - lo
        } else {
            0.0
        }
    };
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|a, b| spread(*b).partial_cmp(&spread(*a)).unwrap_or(std::cmp::Ordering::Equal));
    let (ax, ay) = (axes[0], axes[1]);
    let names = ["x", "y", "z"];
    let n = tasks.len().max(1) as u32;
    let size = (PANEL_W * n, PANEL_H);
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(backend)?;
        let panels = root.split_evenly((1, n as usize));
        for (t, panel) in panels.into_iter().enumerate().take(tasks.len()) {
            let etas: Vec<f64> = points.iter().filter_map(|(_, e)| e[t]).collect();
            let (e0, e1) = etas.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| (a.min(*e), b.max(*e)));
            let (e0, e1) = if e0.is_finite() { (e0, if e1 > e0 { e1 } else { e0 + 1e-9 }) } else { (0.0, 1.0) };
            let (plot_area, bar_area) = panel.split_horizontally(PANEL_W - 110);
            let range = |k: usize| {
                let (lo, hi) = points
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (p, _)| (lo.min(p[k]), hi.max(p[k])));
                if lo.is_finite() {
                    let pad = ((hi - lo) * 0.05).max(1e-3);
                    (lo - pad)..(hi + pad)
                } else {
                    -1.0..1.0
                }
            };
            let mut chart = ChartBuilder::on(&plot_area)
                .caption(
                    match ranking.best[t].first() {
                        Some(b) => format!(
                            "{} — {}: best {} (ringed), eta* = {:.4} {}",
                            scenario.name, tasks[t], b.id, b.eta, units[t]
                        ),
                        None => format!("{} — {}: no candidate has an eta*", scenario.name, tasks[t]),
                    },
                    ("sans-serif", 15),
                )
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(range(ax), range(ay))
                .map_err(backend)?;
            chart
                .configure_mesh()
                .x_desc(format!("{} in {{b}}, m", names[ax]))
                .y_desc(format!("{} in {{b}}, m", names[ay]))
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(backend)?;
            chart
                .draw_series(points.iter().map(|(p, e)| {
                    let colour = match e[t] {
                        Some(v) => viridis((v - e0) / (e1 - e0)).filled(),
                        None => RGBColor(190, 190, 190).filled(),
                    };
                    Circle::new((p[ax], p[ay]), 3, colour)
                }))
                .map_err(backend)?;
            if let Some(best) = ranking.best[t].first() {
                if let Some(f) = best.fingers.iter().find(|f| f.moved) {
                    let at = (f.contact_m[ax], f.contact_m[ay]);
                    chart.draw_series([Circle::new(at, 8, BLACK.stroke_width(2))]).map_err(backend)?;
                }
            }
            // the colour bar, with the unit
            let mut bar = ChartBuilder::on(&bar_area)
                .margin_top(40)
                .margin_bottom(50)
                .margin_right(10)
                .y_label_area_size(55)
                .caption(format!("eta*, {}", units[t]), ("sans-serif", 13))
                .build_cartesian_2d(0.0..1.0, e0..e1)
                .map_err(backend)?;
            bar.configure_mesh()
                .disable_x_mesh()
                .disable_x_axis()
                .disable_y_mesh()
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(backend)?;
            let steps = 100;
            bar.draw_series((0..steps).map(|i| {
                let a = e0 + (e1 - e0) * i as f64 / steps as f64;
                let b = e0 + (e1 - e0) * (i + 1) as f64 / steps as f64;
                Rectangle::new([(0.0, a), (1.0, b)], viridis((i as f64 + 0.5) / steps as f64).filled())
            }))
            .map_err(backend)?;
        }
        root.present().map_err(backend)?;
    }
    write_png(path, size, &buf)
}
