//! `harness gws SCENARIO --case ID --pose INDEX [--axes fx,fz,ty] [--directions N] [--slice AXIS=VALUE] [--out DIR]`:
//! the boundary of the grasp wrench space at one pose (computed by
//! grasp-pipeline's `gws` module), written with its plots and recordings to
//! `OUT/<scenario>/gws/<case>_pose<K>_<axes>[_<slice>]/`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use grasp_pipeline::gws::{gws_boundary, polygon_order, BoundaryPoint, GwsRequest};
use grasp_scene::Scenario;
use plotters::prelude::*;

use crate::exit;

/// Options of `harness gws`.
pub struct GwsOptions {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Case id.
    pub case: String,
    /// Pose index along the motion.
    pub pose: usize,
    /// Wrench axes of the subspace (`fx,fz,ty`).
    pub axes: String,
    /// Number of directions.
    pub directions: usize,
    /// `AXIS=VALUE`: restrict to the plane where that axis has that value.
    pub slice: Option<String>,
    /// Output directory.
    pub out: PathBuf,
    /// Skip the recordings (gws.mcap, gws.rrd).
    pub no_log: bool,
}

/// `harness gws`.
pub fn run(opts: &GwsOptions) -> anyhow::Result<u8> {
    let request = GwsRequest::parse(&opts.case, opts.pose, &opts.axes, opts.directions, opts.slice.as_deref())?;
    let scenario = Scenario::load(&opts.scenario)?;
    let b = gws_boundary(&scenario, &request)?;
    let dir = opts.out.join(&scenario.name).join("gws").join(b.dir_name());
    let partial = dir.with_extension("partial");
    if partial.exists() {
        std::fs::remove_dir_all(&partial)?;
    }
    std::fs::create_dir_all(&partial).with_context(|| format!("creating {}", partial.display()))?;
    std::fs::write(partial.join("boundary.csv"), b.to_csv())?;
    std::fs::write(partial.join("boundary.obj"), b.to_obj())?;
    plot(&partial, &b.axes, &b.boundary, &b.faces)?;
    std::fs::write(partial.join("gws.json"), b.to_json()?)?;
    if !opts.no_log && scenario.output.record {
        let surface = b.surface();
        if scenario.output.mcap {
            grasp_record::write_gws_mcap(&partial, &surface)?;
        }
        #[cfg(feature = "rerun")]
        if scenario.output.rerun {
            grasp_rerun::write_gws_rrd(&partial, &surface)?;
        }
    }
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::rename(&partial, &dir)?;

    println!(
        "{} case {} pose {} (s = {:.4}): grasp wrench space in ({})",
        b.scenario,
        b.case,
        b.pose,
        b.s,
        b.axes.join(", ")
    );
    if let Some(s) = &b.slice {
        println!("slice: {} = {}", s.axis, s.value);
    }
    if b.empty {
        println!(
            "empty: no admissible contact forces produce any wrench of this subspace (the object cannot be held here)"
        );
    } else {
        println!(
            "method: {}; {} boundary points from {} directions in {:.3} s (with verification {:.3} s)",
            serde_json::to_value(b.method)?.as_str().unwrap_or_default(),
            b.points,
            b.directions,
            b.solve_s,
            b.total_s
        );
        if b.unbounded_directions > 0 {
            println!("unbounded in {} directions (skipped)", b.unbounded_directions);
        }
        println!(
            "verified: {}/{} inside at 0.999, {}/{} outside at 1.001",
            b.verified.inside, b.points, b.verified.outside, b.points
        );
        for t in &b.tasks {
            println!("task {}: boundary at {:?} (eta = {:.6})", t.task, t.wrench, t.eta);
        }
    }
    println!("wrote {}", dir.display());
    Ok(if b.verified_ok() { exit::OK } else { exit::CHECK_FAILED })
}

fn plot(dir: &Path, axes: &[&str], points: &[BoundaryPoint], faces: &[[usize; 3]]) -> anyhow::Result<()> {
    crate::plot::register_font();
    let svg = dir.join("boundary.svg");
    draw(SVGBackend::new(&svg, (720, 600)).into_drawing_area(), axes, points, faces)?;
    let size = (720, 600);
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    draw(BitMapBackend::with_buffer(&mut buf, size).into_drawing_area(), axes, points, faces)?;
    crate::plot::write_png(&dir.join("boundary.png"), size, &buf)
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
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e:?}");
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
