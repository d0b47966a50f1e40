//! The pictures of `harness gws`: `boundary.svg` and `boundary.png`, the
//! boundary of the grasp wrench space in 2 or 3 wrench axes (a polygon, or a
//! triangulated surface seen at an angle), the task wrenches marked in red.

use std::path::Path;

use grasp_pipeline::gws::{polygon_order, BoundaryPoint};
use plotters::prelude::*;

use super::png::{backend, register_font, write_png};
use crate::error::OutputError;

/// Writes `boundary.svg` and `boundary.png` into `dir`.
pub fn write_boundary_plots(
    dir: &Path,
    axes: &[&str],
    points: &[BoundaryPoint],
    faces: &[[usize; 3]],
) -> Result<(), OutputError> {
    register_font();
    let size = (720, 600);
    let mut svg = String::new();
    draw(SVGBackend::with_string(&mut svg, size).into_drawing_area(), axes, points, faces)?;
    grasp_io::write_file(&dir.join("boundary.svg"), svg.as_bytes())?;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    draw(BitMapBackend::with_buffer(&mut buf, size).into_drawing_area(), axes, points, faces)?;
    write_png(&dir.join("boundary.png"), size, &buf)
}

fn label(axis: &str) -> String {
    match axis {
        "fx" | "fy" | "fz" => format!("{axis} (N)"),
        other => format!("{other} (N·m)"),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    axes: &[&str],
    points: &[BoundaryPoint],
    faces: &[[usize; 3]],
) -> Result<(), OutputError>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| backend(e);
    root.fill(&WHITE).map_err(e)?;
    if points.is_empty() {
        return root.present().map_err(e);
    }
    // A robust extent per axis (2nd to 98th percentile, widened; the same frame as gws.rrd's):
    // where the set is unbounded (a support whose force has no upper limit), a few rays run very
    // far and would flatten the picture; they are clamped to the frame.
    let coords: Vec<Vec<f64>> = points.iter().map(|p| p.coords.clone()).collect();
    let ranges: Vec<std::ops::Range<f64>> =
        grasp_record::clip_ranges(&coords, axes.len()).into_iter().map(|(lo, hi)| lo..hi).collect();
    let range = |k: usize| ranges[k].clone();
    let clamped: Vec<BoundaryPoint> = points
        .iter()
        .map(|p| BoundaryPoint {
            coords: p.coords.iter().enumerate().map(|(k, c)| c.clamp(ranges[k].start, ranges[k].end)).collect(),
            ..p.clone()
        })
        .collect();
    let points = &clamped[..];
    let task_style = ShapeStyle::from(&RED).filled();
    if axes.len() == 2 {
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("grasp wrench space ({}, {})", axes[0], axes[1]), ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(range(0), range(1))
            .map_err(e)?;
        chart.configure_mesh().x_desc(label(axes[0])).y_desc(label(axes[1])).draw().map_err(e)?;
        let order = polygon_order(points);
        let poly: Vec<(f64, f64)> = order.iter().map(|&i| (points[i].coords[0], points[i].coords[1])).collect();
        chart.draw_series(std::iter::once(Polygon::new(poly.clone(), BLUE.mix(0.2)))).map_err(e)?;
        let mut closed = poly;
        closed.push(closed[0]);
        chart.draw_series(std::iter::once(PathElement::new(closed, BLUE.stroke_width(2)))).map_err(e)?;
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.task.is_some())
                    .map(|p| Circle::new((p.coords[0], p.coords[1]), 5, task_style)),
            )
            .map_err(e)?;
        chart
            .draw_series(points.iter().filter(|p| p.task.is_some()).map(|p| {
                Text::new(
                    format!("task {}", p.task.as_deref().unwrap_or("")),
                    (p.coords[0], p.coords[1]),
                    ("sans-serif", 15),
                )
            }))
            .map_err(e)?;
    } else {
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("grasp wrench space ({}, {}, {})", axes[0], axes[1], axes[2]), ("sans-serif", 20))
            .margin(16)
            .build_cartesian_3d(range(0), range(1), range(2))
            .map_err(e)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.35;
            p.scale = 0.85;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .x_formatter(&|v| format!("{v:.1}"))
            .y_formatter(&|v| format!("{v:.1}"))
            .z_formatter(&|v| format!("{v:.2}"))
            .draw()
            .map_err(e)?;
        // plotters' 3D axes are (x, y = up, z): the second wrench axis is up.
        let xyz = |p: &BoundaryPoint| (p.coords[0], p.coords[1], p.coords[2]);
        chart
            .draw_series(faces.iter().map(|f| {
                Polygon::new(vec![xyz(&points[f[0]]), xyz(&points[f[1]]), xyz(&points[f[2]])], BLUE.mix(0.12))
            }))
            .map_err(e)?;
        chart
            .draw_series(faces.iter().map(|f| {
                PathElement::new(
                    vec![xyz(&points[f[0]]), xyz(&points[f[1]]), xyz(&points[f[2]]), xyz(&points[f[0]])],
                    BLUE.mix(0.35).stroke_width(1),
                )
            }))
            .map_err(e)?;
        chart
            .draw_series(points.iter().filter(|p| p.task.is_some()).map(|p| Circle::new(xyz(p), 5, task_style)))
            .map_err(e)?;
        root.draw(&Text::new(
            format!(
                "axes: x = {}, up = {}, depth = {}; red: task wrenches",
                label(axes[0]),
                label(axes[1]),
                label(axes[2])
            ),
            (20, 570),
            ("sans-serif", 14),
        ))
        .map_err(e)?;
    }
    root.present().map_err(e)
}
