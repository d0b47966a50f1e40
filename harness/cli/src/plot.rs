//! Plots in the style of the paper's figures: `eta` against the motion
//! coordinate, one curve per parameter value, one panel per task; SVG and PNG.
//! Text uses the bundled DejaVu Sans (assets/fonts, free licence), so nothing
//! is looked up on the system.

use std::path::Path;

use anyhow::Context;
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
    for (ti, (task, panel)) in tasks.iter().zip(panels.iter()).enumerate() {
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
        y0 = y0.min(0.0);
        let pad = ((y1 - y0) * 0.08).max(1e-3);
        let unit = if scenario.variants[0].tasks[ti].pitch.and_then(|p| p.finite()).is_some() { "N" } else { "N·m" };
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
            .y_desc(format!("eta ({unit})"))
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
            for (k, run) in runs.into_iter().enumerate() {
                let series = chart
                    .draw_series(LineSeries::new(run, color.stroke_width(2)))
                    .map_err(|e| anyhow::anyhow!("{e:?}"))?;
                if k == 0 {
                    series
                        .label(label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
                }
            }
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
