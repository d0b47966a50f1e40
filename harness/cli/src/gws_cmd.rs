//! `harness gws SCENARIO --case ID --pose INDEX [--axes fx,fz,ty] [--directions N] [--slice AXIS=VALUE] [--out DIR]`:
//! the boundary of the grasp wrench space (SPEC section 3's set, external
//! wrench included) restricted to a 2D or 3D subspace of wrench coordinates
//! in `{b}`.
//!
//! Method: ray shooting from the origin of the subspace (or the slice's
//! point) along directions spread evenly (even angles in 2D, a Fibonacci
//! sphere in 3D), one SOCP per direction, solved in parallel with the problem
//! structure reused per thread. When the origin is not inside the set (some
//! ray has `t <= 0`), the rays do not describe the boundary and the support
//! function is used instead: the support point of the set in each direction
//! (directions where the set is unbounded are reported and skipped). When no
//! wrench of the subspace can be produced at all (the object cannot be held
//! there), that is the result. Every boundary point is verified: moved 0.1%
//! outward from the centre it is outside the set, 0.1% inward it is inside.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use grasp_metric::{even_directions, MetricSettings, MetricSolver, Probe, WRENCH_AXES};
use grasp_scene::{compile_pose, task_in_body, Scenario};
use nalgebra::Vector6;
use plotters::prelude::*;
use rayon::prelude::*;
use serde_json::json;

use crate::{exit, run_cmd, BadInput};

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

fn bad_input(msg: String) -> anyhow::Error {
    BadInput(anyhow::anyhow!(msg)).into()
}

fn axis_index(name: &str) -> anyhow::Result<usize> {
    let n = name.trim().to_ascii_lowercase();
    let n = match n.as_str() {
        "taux" | "mx" => "tx",
        "tauy" | "my" => "ty",
        "tauz" | "mz" => "tz",
        other => other,
    };
    WRENCH_AXES.iter().position(|a| *a == n).ok_or_else(|| {
        bad_input(format!("--axes/--slice: unknown wrench axis {name:?}; valid: {}", WRENCH_AXES.join(", ")))
    })
}

/// A boundary point.
struct Point {
    direction: Vec<f64>,
    coords: Vec<f64>,
    value: f64,
    task: Option<String>,
}

/// `harness gws`.
pub fn run(opts: &GwsOptions) -> anyhow::Result<u8> {
    let axes: Vec<usize> = opts.axes.split(',').map(axis_index).collect::<Result<_, _>>()?;
    if axes.len() < 2 || axes.len() > 3 || (1..axes.len()).any(|i| axes[..i].contains(&axes[i])) {
        return Err(bad_input(format!("--axes: give 2 or 3 distinct wrench axes, got {:?}", opts.axes)));
    }
    let (slice_axis, slice_value) = match &opts.slice {
        None => (None, 0.0),
        Some(s) => {
            let (a, v) =
                s.split_once('=').ok_or_else(|| bad_input(format!("--slice: expected AXIS=VALUE, got {s:?}")))?;
            let a = axis_index(a)?;
            if !axes.contains(&a) {
                return Err(bad_input(format!("--slice: {} is not one of --axes {}", WRENCH_AXES[a], opts.axes)));
            }
            let v: f64 = v.trim().parse().map_err(|_| bad_input(format!("--slice: {v:?} is not a number")))?;
            if !v.is_finite() {
                return Err(bad_input("--slice: the value must be finite".into()));
            }
            (Some(a), v)
        }
    };
    let free: Vec<usize> = axes.iter().copied().filter(|a| Some(*a) != slice_axis).collect();
    if free.len() < 2 {
        return Err(bad_input("--slice leaves fewer than 2 axes: give 3 axes to slice".into()));
    }
    if opts.directions < 8 {
        return Err(bad_input(format!("--directions: at least 8, got {}", opts.directions)));
    }

    let scenario = Scenario::load(&opts.scenario).map_err(run_cmd::bad)?;
    let Some(case) = scenario.cases.iter().find(|c| c.id == opts.case) else {
        let ids: Vec<&str> = scenario.cases.iter().map(|c| c.id.as_str()).collect();
        return Err(bad_input(format!("--case: no case {:?} in {}; cases are {ids:?}", opts.case, scenario.name)));
    };
    let poses = scenario.poses(case.variant);
    let Some(pose) = poses.get(opts.pose) else {
        return Err(bad_input(format!("--pose: {} is out of range 0..{}", opts.pose, poses.len().saturating_sub(1))));
    };
    let model = scenario.model(case);
    let problem = compile_pose(model, &model.tasks[case.task], pose)
        .map_err(|e| bad_input(format!("{}: {}: {}", scenario.path.display(), e.field, e.message)))?;

    let mut origin = Vector6::zeros();
    if let Some(a) = slice_axis {
        origin[a] = slice_value;
    }
    let embed = |d: &[f64]| {
        let mut w = Vector6::zeros();
        for (k, &a) in free.iter().enumerate() {
            w[a] = d[k];
        }
        w
    };
    // Directions: evenly spread, plus every task wrench of the scenario that
    // lies in the subspace (so that it is a vertex of the computed boundary).
    let mut dirs: Vec<(Vec<f64>, Option<String>)> =
        even_directions(free.len(), opts.directions).into_iter().map(|d| (d, None)).collect();
    for t in &model.tasks {
        let u = task_in_body(model, t, pose).unit_wrench().to_vector();
        let outside: f64 = (0..6).filter(|a| !free.contains(a)).map(|a| u[a].abs()).sum();
        let inside: Vec<f64> = free.iter().map(|&a| u[a]).collect();
        let n = inside.iter().map(|v| v * v).sum::<f64>().sqrt();
        if outside < 1e-9 && n > 1e-9 && slice_value == 0.0 {
            dirs.push((inside.iter().map(|v| v / n).collect(), Some(t.name.clone())));
        }
    }

    let start = Instant::now();
    let settings = MetricSettings::default();
    let rays: Vec<Probe> = dirs
        .par_iter()
        .map_init(
            || MetricSolver::new(settings.clone()).expect("valid settings"),
            |solver, (d, _)| solver.ray(&problem, &origin, &embed(d)),
        )
        .collect::<Result<_, _>>()?;
    let mut method = "ray_shooting";
    let mut unbounded_dirs = 0;
    let empty = rays.iter().any(|r| matches!(r, Probe::Empty));
    let origin_inside = rays.iter().all(|r| matches!(r, Probe::Optimal { value, .. } if *value > 1e-9));
    let mut points = Vec::new();
    if empty {
        method = "none";
    } else if origin_inside {
        for ((d, task), r) in dirs.iter().zip(&rays) {
            if let Probe::Optimal { value, wrench } = r {
                points.push(Point {
                    direction: d.clone(),
                    coords: free.iter().map(|&a| wrench[a]).collect(),
                    value: *value,
                    task: task.clone(),
                });
            }
        }
    } else {
        method = "support_function";
        let basis: Vec<Vector6<f64>> = free.iter().map(|&a| Vector6::ith(a, 1.0)).collect();
        let supports: Vec<Probe> = dirs
            .par_iter()
            .map_init(
                || MetricSolver::new(settings.clone()).expect("valid settings"),
                |solver, (d, _)| solver.support(&problem, &origin, &basis, d),
            )
            .collect::<Result<_, _>>()?;
        for ((d, task), r) in dirs.iter().zip(&supports) {
            match r {
                Probe::Optimal { value, wrench } => points.push(Point {
                    direction: d.clone(),
                    coords: free.iter().map(|&a| wrench[a]).collect(),
                    value: *value,
                    task: task.clone(),
                }),
                Probe::Unbounded(_) => unbounded_dirs += 1,
                _ => {}
            }
        }
    }
    let failures = rays.iter().filter(|r| matches!(r, Probe::Failure(_))).count();
    let solve_s = start.elapsed().as_secs_f64();

    // Verification: 0.1% outward is outside, 0.1% inward inside.
    let centre: Vec<f64> = if method == "ray_shooting" || points.is_empty() {
        free.iter().map(|&a| origin[a]).collect()
    } else {
        (0..free.len()).map(|k| points.iter().map(|p| p.coords[k]).sum::<f64>() / points.len() as f64).collect()
    };
    let at = |p: &Point, scale: f64| {
        let mut w = origin;
        for (k, &a) in free.iter().enumerate() {
            w[a] = centre[k] + scale * (p.coords[k] - centre[k]);
        }
        w
    };
    let checks: Vec<(bool, bool)> = points
        .par_iter()
        .map_init(
            || MetricSolver::new(settings.clone()).expect("valid settings"),
            |solver, p| {
                Ok::<_, anyhow::Error>((
                    solver.contains(&problem, &at(p, 0.999))?,
                    !solver.contains(&problem, &at(p, 1.001))?,
                ))
            },
        )
        .collect::<Result<_, _>>()?;
    let inside_ok = checks.iter().filter(|c| c.0).count();
    let outside_ok = checks.iter().filter(|c| c.1).count();
    let total_s = start.elapsed().as_secs_f64();

    let axis_names: Vec<&str> = free.iter().map(|&a| WRENCH_AXES[a]).collect();
    let slice_name = slice_axis.map(|a| format!("_{}={}", WRENCH_AXES[a], slice_value)).unwrap_or_default();
    let dir = opts.out.join(&scenario.name).join("gws").join(format!(
        "{}_pose{}_{}{}",
        case.id.replace(['/', '='], "_").replace(',', "__"),
        opts.pose,
        axis_names.join("-"),
        slice_name
    ));
    let partial = dir.with_extension("partial");
    if partial.exists() {
        std::fs::remove_dir_all(&partial)?;
    }
    std::fs::create_dir_all(&partial).with_context(|| format!("creating {}", partial.display()))?;
    // The boundary's connectivity: triangles in 3D, the closed polygon in 2D.
    let faces = if free.len() == 3 { triangulate(&points) } else { Vec::new() };
    let polygon = if free.len() == 2 { polygon_order(&points) } else { Vec::new() };
    write_outputs(&partial, &axis_names, &points, &faces, &polygon)?;
    let summary = json!({
        "scenario": scenario.name, "case": case.id, "pose": opts.pose, "s": pose.s,
        "axes": axis_names, "slice": slice_axis.map(|a| json!({ "axis": WRENCH_AXES[a], "value": slice_value })),
        "method": method, "origin_inside": origin_inside, "empty": empty,
        "directions": dirs.len(), "points": points.len(), "unbounded_directions": unbounded_dirs,
        "solver_failures": failures,
        "verified": { "inside_at_0.999": inside_ok, "outside_at_1.001": outside_ok, "of": points.len() },
        "solve_s": solve_s, "total_s": total_s,
        "tasks": points.iter().filter(|p| p.task.is_some()).map(|p| json!({ "task": p.task, "wrench": p.coords, "eta": p.value })).collect::<Vec<_>>(),
        "boundary": points.iter().map(|p| json!({ "direction": p.direction, "point": p.coords, "value": p.value })).collect::<Vec<_>>(),
        "faces": faces,
    });
    std::fs::write(partial.join("gws.json"), serde_json::to_string_pretty(&summary)?)?;
    if !opts.no_log && scenario.output.record {
        let surface = grasp_record::GwsSurface {
            scenario: scenario.name.clone(),
            case: case.id.clone(),
            pose: opts.pose,
            axes: axis_names.iter().map(|a| a.to_string()).collect(),
            method: method.to_string(),
            points: points
                .iter()
                .map(|p| [p.coords[0], p.coords[1], p.coords.get(2).copied().unwrap_or(0.0)])
                .collect(),
            triangles: faces.iter().map(|f| [f[0] as u32, f[1] as u32, f[2] as u32]).collect(),
            polygon: polygon.iter().map(|&i| i as u32).collect(),
            tasks: points
                .iter()
                .filter_map(|p| {
                    p.task
                        .as_ref()
                        .map(|t| (t.clone(), [p.coords[0], p.coords[1], p.coords.get(2).copied().unwrap_or(0.0)]))
                })
                .collect(),
        };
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
        scenario.name,
        case.id,
        opts.pose,
        pose.s,
        axis_names.join(", ")
    );
    if let Some(a) = slice_axis {
        println!("slice: {} = {slice_value}", WRENCH_AXES[a]);
    }
    if empty {
        println!(
            "empty: no admissible contact forces produce any wrench of this subspace (the object cannot be held here)"
        );
    } else {
        println!(
            "method: {method}; {} boundary points from {} directions in {:.3} s (with verification {:.3} s)",
            points.len(),
            dirs.len(),
            solve_s,
            total_s
        );
        if unbounded_dirs > 0 {
            println!("unbounded in {unbounded_dirs} directions (skipped)");
        }
        println!(
            "verified: {inside_ok}/{} inside at 0.999, {outside_ok}/{} outside at 1.001",
            points.len(),
            points.len()
        );
        for p in points.iter().filter(|p| p.task.is_some()) {
            println!("task {}: boundary at {:?} (eta = {:.6})", p.task.as_deref().unwrap_or(""), p.coords, p.value);
        }
    }
    println!("wrote {}", dir.display());
    let ok = inside_ok == points.len() && outside_ok == points.len() && failures == 0;
    Ok(if ok { exit::OK } else { exit::CHECK_FAILED })
}

/// Triangles of a 3D boundary: the convex hull of the unit directions
/// (every direction of a Fibonacci sphere is a hull vertex), whose faces map
/// to the boundary points of the same directions.
fn triangulate(points: &[Point]) -> Vec<[usize; 3]> {
    use parry3d_f64::math::Vector as PVector;
    let dirs: Vec<PVector> =
        points.iter().map(|p| PVector::new(p.direction[0], p.direction[1], p.direction[2])).collect();
    if dirs.len() < 4 {
        return Vec::new();
    }
    let (verts, faces) = parry3d_f64::transformation::convex_hull(&dirs);
    let index_of = |v: &PVector| {
        dirs.iter().position(|d| (d.x - v.x).abs() < 1e-12 && (d.y - v.y).abs() < 1e-12 && (d.z - v.z).abs() < 1e-12)
    };
    let map: Vec<Option<usize>> = verts.iter().map(index_of).collect();
    faces.iter().filter_map(|f| Some([map[f[0] as usize]?, map[f[1] as usize]?, map[f[2] as usize]?])).collect()
}

fn write_outputs(
    dir: &Path,
    axes: &[&str],
    points: &[Point],
    faces: &[[usize; 3]],
    polygon: &[usize],
) -> anyhow::Result<()> {
    let mut csv = String::new();
    let d_names: Vec<String> = axes.iter().map(|a| format!("d_{a}")).collect();
    let _ = writeln!(csv, "{},{},value,task", d_names.join(","), axes.join(","));
    for p in points {
        let d: Vec<String> = p.direction.iter().map(|v| format!("{v}")).collect();
        let c: Vec<String> = p.coords.iter().map(|v| format!("{v}")).collect();
        let _ = writeln!(csv, "{},{},{},{}", d.join(","), c.join(","), p.value, p.task.as_deref().unwrap_or(""));
    }
    std::fs::write(dir.join("boundary.csv"), csv)?;
    // OBJ: vertices, then faces (3D) or one closed polyline (2D).
    let mut obj = format!("# grasp wrench space boundary; vertex coordinates are ({})\n", axes.join(", "));
    for p in points {
        let z = p.coords.get(2).copied().unwrap_or(0.0);
        let _ = writeln!(obj, "v {} {} {}", p.coords[0], p.coords[1], z);
    }
    if axes.len() == 3 {
        for f in faces {
            let _ = writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
        }
    } else {
        let idx: Vec<String> = polygon.iter().chain(polygon.first()).map(|i| (i + 1).to_string()).collect();
        let _ = writeln!(obj, "l {}", idx.join(" "));
    }
    std::fs::write(dir.join("boundary.obj"), obj)?;
    plot(dir, axes, points, faces)?;
    Ok(())
}

/// Points of a 2D boundary in angular order about their centroid.
fn polygon_order(points: &[Point]) -> Vec<usize> {
    let n = points.len().max(1) as f64;
    let cx = points.iter().map(|p| p.coords[0]).sum::<f64>() / n;
    let cy = points.iter().map(|p| p.coords[1]).sum::<f64>() / n;
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let aa = (points[a].coords[1] - cy).atan2(points[a].coords[0] - cx);
        let bb = (points[b].coords[1] - cy).atan2(points[b].coords[0] - cx);
        aa.total_cmp(&bb)
    });
    order
}

fn plot(dir: &Path, axes: &[&str], points: &[Point], faces: &[[usize; 3]]) -> anyhow::Result<()> {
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
    points: &[Point],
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
    // A robust extent per axis (2nd to 98th percentile, widened): where the
    // set is unbounded (a support whose force has no upper limit), a few rays
    // run very far and would flatten the picture; they are clamped to the frame.
    let ranges: Vec<std::ops::Range<f64>> = (0..axes.len())
        .map(|k| {
            let mut v: Vec<f64> = points.iter().map(|p| p.coords[k]).collect();
            v.sort_by(f64::total_cmp);
            let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
            let (lo, hi) = (q(0.02).min(0.0), q(0.98).max(0.0));
            let pad = ((hi - lo) * 0.3).max(1e-6);
            (lo - pad)..(hi + pad)
        })
        .collect();
    let range = |k: usize| ranges[k].clone();
    let clamped: Vec<Point> = points
        .iter()
        .map(|p| Point {
            direction: p.direction.clone(),
            coords: p.coords.iter().enumerate().map(|(k, c)| c.clamp(ranges[k].start, ranges[k].end)).collect(),
            value: p.value,
            task: p.task.clone(),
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
        let xyz = |p: &Point| (p.coords[0], p.coords[1], p.coords[2]);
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
