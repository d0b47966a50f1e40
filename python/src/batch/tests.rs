use std::path::Path;

use grasp_metric::{parse_problem, read_problem, solve, MetricSettings, ProblemFormat};

use super::*;

fn door() -> GraspProblem {
    read_problem(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/problems/door_handle_x005_t10.toml")))
        .expect("the shipped problem reads")
}

/// The door handle at `x_c` and `theta` as a problem file, every number
/// written with its shortest round-trip text.
fn door_file(x_c: f64, theta: f64) -> String {
    let finger = |name: &str, y: f64, ny: f64| {
        format!(
            "[[finger]]\nname = \"{name}\"\nposition = [{x_c:?}, {y:?}, 0.0]\nnormal = [0.0, {ny:?}, 0.0]\n\
             tangent = [1.0, 0.0, 0.0]\nmodel = \"sfce\"\nmu = 0.2\ne = [1.0, 1.0, 0.03]\nfn_max = 20.0\n"
        )
    };
    format!(
        "[task]\ndirection = [0.0, 0.0, -1.0]\npitch = \"inf\"\n{}{}[[environment]]\nname = \"hinge\"\nmodel = \"fixed\"\n\
         position = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\ntangent = [1.0, 0.0, 0.0]\nfixed = {{ mz = {:?} }}\n",
        finger("c1", 0.02, -1.0),
        finger("c2", -0.02, 1.0),
        0.6 * theta
    )
}

struct DoorBatch {
    positions: Vec<f64>,
    normals: Vec<f64>,
    tangents: Vec<f64>,
    fixed: Vec<f64>,
    grid: Vec<(f64, f64)>,
}

fn door_batch() -> DoorBatch {
    let mut grid = Vec::new();
    for i in 0..5 {
        for k in 0..7 {
            grid.push((0.05 * f64::from(i), (10.0 * f64::from(k)).to_radians()));
        }
    }
    let mut b = DoorBatch { positions: vec![], normals: vec![], tangents: vec![], fixed: vec![], grid };
    for &(x_c, theta) in &b.grid {
        b.positions.extend([x_c, 0.02, 0.0, x_c, -0.02, 0.0, 0.0, 0.0, 0.0]);
        b.normals.extend([0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        b.tangents.extend([1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        b.fixed.extend([0.0; 12]);
        b.fixed.extend([0.0, 0.0, 0.0, 0.0, 0.0, 0.6 * theta]);
    }
    b
}

fn solve_all(batch: &Batch<'_>) -> (Vec<f64>, Vec<u8>) {
    let n = batch.len();
    let (mut eta, mut status, mut iterations) = (vec![0.0; n], vec![0; n], vec![0; n]);
    let out = Outputs { eta: &mut eta, status: &mut status, iterations: &mut iterations, wrenches: None };
    batch.solve_range(0..n, &MetricSettings::default(), out).expect("a good batch");
    (eta, status)
}

#[test]
fn a_batch_gives_the_bits_of_its_problem_files_and_the_closed_form() {
    let b = door_batch();
    let n = b.grid.len();
    let arrays = [
        (Field::Positions, vec![n, 3, 3], b.positions.as_slice()),
        (Field::Normals, vec![n, 3, 3], b.normals.as_slice()),
        (Field::Tangents, vec![n, 3, 3], b.tangents.as_slice()),
        (Field::Fixed, vec![n, 3, 6], b.fixed.as_slice()),
    ];
    let batch = Batch::new(door(), &arrays).unwrap();
    let (eta, status) = solve_all(&batch);
    for (i, &(x_c, theta)) in b.grid.iter().enumerate() {
        let file = parse_problem(&door_file(x_c, theta), "door.toml", ProblemFormat::Toml).unwrap();
        assert_eq!(batch.problem(i).unwrap(), file, "problem {i}");
        let single = solve(&file, &MetricSettings::default()).unwrap();
        assert_eq!(status[i], 0);
        assert_eq!(eta[i].to_bits(), single.eta().unwrap().to_bits(), "problem {i}: the batch and the file");
        // 20 (x_c + mu H/2) + 20 max(0, mu H/2 - x_c) - k_t theta, mu H / 2 = 0.004
        let closed = 20.0 * (x_c + 0.004) + 20.0 * (0.004 - x_c).max(0.0) - 0.6 * theta;
        assert!((eta[i] - closed).abs() < 1e-6, "problem {i}: {} vs {closed}", eta[i]);
    }
}

#[test]
fn broadcast_arrays_and_the_template_fill_what_is_not_batched() {
    let x: Vec<f64> = (0..4)
        .flat_map(|k| [0.05 + 0.05 * f64::from(k), 0.02, 0.0, 0.05 + 0.05 * f64::from(k), -0.02, 0.0, 0.0, 0.0, 0.0])
        .collect();
    let mu = [0.2, 0.2, 0.0];
    let arrays = [(Field::Positions, vec![4, 3, 3], x.as_slice()), (Field::Mu, vec![3], mu.as_slice())];
    let batch = Batch::new(door(), &arrays).unwrap();
    let (eta, _) = solve_all(&batch);
    for (k, e) in eta.iter().enumerate() {
        let x_c = 0.05 + 0.05 * k as f64;
        let closed = 20.0 * (x_c + 0.004) - 0.6 * 10f64.to_radians();
        assert!((e - closed).abs() < 1e-6, "{k}: {e} vs {closed}");
    }
}

#[test]
fn bad_shapes_and_empty_batches_name_the_array() {
    let three = vec![0.0; 6 * 3];
    let e = Batch::new(door(), &[(Field::Positions, vec![3, 2, 3], three.as_slice())]).unwrap_err();
    assert_eq!(e.field, "positions");
    assert!(e.message.contains("shape (3, 2, 3), expected (3, 3) or (B, 3, 3)"), "{}", e.message);
    let ok = vec![0.0; 2 * 9];
    let mu = vec![0.2; 3 * 3];
    let e =
        Batch::new(door(), &[(Field::Positions, vec![2, 3, 3], ok.as_slice()), (Field::Mu, vec![3, 3], mu.as_slice())])
            .unwrap_err();
    assert_eq!(e.field, "mu");
    assert!(e.message.contains("but positions has 2"), "{}", e.message);
    let e = Batch::new(door(), &[(Field::Positions, vec![0, 3, 3], &[][..])]).unwrap_err();
    assert_eq!(e.field, "positions");
    assert!(e.message.contains("empty"), "{}", e.message);
    let e = Batch::new(door(), &[(Field::Mu, vec![3], mu[..3].as_ref())]).unwrap_err();
    assert!(e.message.contains("no array has the batch dimension"), "{}", e.message);
    let e = Batch::new(door(), &[(Field::TaskPitch, vec![2, 1], &[0.0, 0.0][..])]).unwrap_err();
    assert!(e.message.contains("expected () or (B,)"), "{}", e.message);
}

#[test]
fn a_bad_value_is_named_by_array_and_index() {
    let b = door_batch();
    let n = b.grid.len();
    let mut positions = b.positions.clone();
    positions[9 * 4 + 3 + 2] = f64::NAN; // problem 4, contact 1, z
    let batch = Batch::new(door(), &[(Field::Positions, vec![n, 3, 3], positions.as_slice())]).unwrap();
    let e = batch.problem(4).unwrap_err();
    assert_eq!((e.field.as_str(), e.message.as_str()), ("positions[4, 1, 2]", "must be a finite number, got NaN"));
    let (mut eta, mut status, mut it) = (vec![0.0; n], vec![0; n], vec![0; n]);
    let out = Outputs { eta: &mut eta, status: &mut status, iterations: &mut it, wrenches: None };
    assert_eq!(batch.solve_range(0..n, &MetricSettings::default(), out).unwrap_err(), e);

    let mu: Vec<f64> = (0..n).flat_map(|i| [0.2, if i == 6 { -1.0 } else { 0.2 }, 0.0]).collect();
    let batch = Batch::new(door(), &[(Field::Mu, vec![n, 3], mu.as_slice())]).unwrap();
    let e = batch.problem(6).unwrap_err();
    assert_eq!(e.field, "mu[6, 1]");
    assert!(e.message.contains("> 0"), "{}", e.message);

    let normals = vec![0.0; 9];
    let batch =
        Batch::new(door(), &[(Field::Normals, vec![3, 3], normals.as_slice()), (Field::Mu, vec![1, 3], &mu[..3])])
            .unwrap();
    assert_eq!(batch.problem(0).unwrap_err().field, "normals[0]");

    let fn_max: Vec<f64> = vec![20.0, 20.0, f64::INFINITY, 20.0, -3.0, f64::INFINITY];
    let batch = Batch::new(door(), &[(Field::FnMax, vec![2, 3], fn_max.as_slice())]).unwrap();
    assert!(batch.problem(0).is_ok());
    assert_eq!(batch.problem(1).unwrap_err().field, "fn_max[1, 1]");
}

#[test]
fn the_arrays_of_problems_solve_to_the_same_eta() {
    let b = door_batch();
    let problems: Vec<GraspProblem> = b
        .grid
        .iter()
        .map(|&(x, t)| parse_problem(&door_file(x, t), "door.toml", ProblemFormat::Toml).unwrap())
        .collect();
    let arrays = arrays_of(&problems).unwrap();
    let borrowed: Vec<(Field, Vec<usize>, &[f64])> =
        arrays.iter().map(|(f, s, d)| (*f, s.clone(), d.as_slice())).collect();
    let batch = Batch::new(problems[0].clone(), &borrowed).unwrap();
    let (eta, _) = solve_all(&batch);
    for (i, p) in problems.iter().enumerate() {
        let single = solve(p, &MetricSettings::default()).unwrap().eta().unwrap();
        assert!((eta[i] - single).abs() <= 1e-12 * (1.0 + single.abs()), "{i}: {} vs {single}", eta[i]);
    }
    let mut other = problems[1].clone();
    other.fingers.pop();
    let e = arrays_of(&[problems[0].clone(), other]).unwrap_err();
    assert_eq!(e.field, "problems[1]");
    assert_eq!(arrays_of(&[]).unwrap_err().field, "problems");
}

/// A batch whose rows set and unset optional values (`fn_min = -inf` is
/// none, a finite pitch then `inf`), tilt the normals with no tangents or
/// positions given (the frames' tangent hints and positions come from the
/// template), with a value the metric refuses at row 4 (`mu = -1`) and one
/// the batch refuses at row 7 (`mu = NaN`).
struct Mixed {
    arrays: Vec<FieldArray>,
    n: usize,
}

fn mixed() -> Mixed {
    let n = 12;
    let (mut normals, mut mu, mut fn_min, mut fn_max, mut pitch) = (vec![], vec![], vec![], vec![], vec![]);
    for i in 0..n {
        let a = 0.05 * i as f64;
        normals.extend([a.sin(), -a.cos(), 0.0, -a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0]);
        let mu0 = if i == 7 { f64::NAN } else { 0.2 + 0.01 * i as f64 };
        mu.extend([mu0, if i == 4 { -1.0 } else { 0.2 }, 0.0]);
        fn_min.extend([if i % 2 == 0 { f64::NEG_INFINITY } else { 0.5 }, f64::NEG_INFINITY, f64::NEG_INFINITY]);
        fn_max.extend([if i % 3 == 0 { f64::INFINITY } else { 20.0 }, 20.0, f64::INFINITY]);
        pitch.push(if i % 2 == 0 { 0.01 } else { f64::INFINITY });
    }
    let arrays = vec![
        (Field::Normals, vec![n, 3, 3], normals),
        (Field::Mu, vec![n, 3], mu),
        (Field::FnMin, vec![n, 3], fn_min),
        (Field::FnMax, vec![n, 3], fn_max),
        (Field::TaskPitch, vec![n], pitch),
        (Field::External, vec![6], vec![0.0, 0.0, -1.0, 0.0, 0.0, 0.0]),
    ];
    Mixed { arrays, n }
}

#[test]
fn a_working_copy_filled_row_after_row_is_each_row_built_fresh() {
    let m = mixed();
    let borrowed: Vec<(Field, Vec<usize>, &[f64])> =
        m.arrays.iter().map(|(f, s, d)| (*f, s.clone(), d.as_slice())).collect();
    let batch = Batch::new(door(), &borrowed).unwrap();
    let mut working = door();
    for i in 0..m.n {
        let filled = batch.fill(&mut working, i).and_then(|()| {
            working.validate().map_err(|e| batch.locate(e, i))?;
            Ok(&working)
        });
        let fresh = batch.problem(i);
        match (i, filled, fresh) {
            (4 | 7, Err(a), Err(b)) => assert_eq!(a, b, "row {i}"),
            // Debug text: every number's shortest round-trip form, -0.0 too.
            (_, Ok(a), Ok(b)) => assert_eq!(format!("{a:?}"), format!("{b:?}"), "row {i}"),
            (_, a, b) => panic!("row {i}: {a:?} vs {b:?}"),
        }
    }
    let e = batch.problem(4).unwrap_err();
    assert_eq!(e.field, "mu[4, 1]");
    assert!(e.message.contains("> 0"), "{}", e.message);
    assert_eq!(
        batch.problem(7).unwrap_err(),
        BatchError { field: "mu[7, 0]".into(), message: "must be a finite number, got NaN".into() }
    );
}

#[test]
fn a_batch_solved_in_chunks_gives_the_bits_of_each_problem_solved_alone() {
    let m = mixed();
    let borrowed: Vec<(Field, Vec<usize>, &[f64])> =
        m.arrays.iter().map(|(f, s, d)| (*f, s.clone(), d.as_slice())).collect();
    let batch = Batch::new(door(), &borrowed).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let settings = MetricSettings::default();
    let (c, mut optimal) = (3, 0);
    for start in (0..m.n).step_by(3) {
        let range = start..start + 3;
        let (mut eta, mut status, mut iterations, mut wrenches) =
            (vec![0.0; 3], vec![0; 3], vec![0; 3], vec![0.0; 3 * c * 6]);
        let out =
            Outputs { eta: &mut eta, status: &mut status, iterations: &mut iterations, wrenches: Some(&mut wrenches) };
        let solved = pool.install(|| batch.solve_range(range.clone(), &settings, out));
        match start {
            3 => assert_eq!(solved.unwrap_err(), batch.problem(4).unwrap_err()),
            6 => assert_eq!(solved.unwrap_err().field, "mu[7, 0]"),
            _ => {
                solved.unwrap();
                for (k, i) in range.enumerate() {
                    let single = solve(&batch.problem(i).unwrap(), &settings).unwrap();
                    let eta_single = single.eta().unwrap_or(f64::NAN);
                    assert_eq!(eta[k].to_bits(), eta_single.to_bits(), "row {i}");
                    assert_eq!(status[k], status_code(single.status().kind()), "row {i}");
                    assert_eq!(iterations[k], single.iterations, "row {i}");
                    let w = &wrenches[k * c * 6..(k + 1) * c * 6];
                    if single.is_optimal() {
                        optimal += 1;
                        let expected: Vec<f64> =
                            single.fingers.iter().chain(&single.environment).flat_map(|cw| cw.wrench_contact).collect();
                        assert_eq!(format!("{w:?}"), format!("{expected:?}"), "row {i}");
                    } else {
                        assert!(w.iter().all(|v| v.is_nan()), "row {i}");
                    }
                }
            }
        }
    }
    // Both kinds of row: an optimum's wrenches and a NaN-filled non-optimum.
    assert!((1..6).contains(&optimal), "{optimal} of the 6 good rows optimal");
    // The whole batch: the lowest bad row, though rows after it are bad too.
    let n = m.n;
    let (mut eta, mut status, mut iterations) = (vec![0.0; n], vec![0; n], vec![0; n]);
    let out = Outputs { eta: &mut eta, status: &mut status, iterations: &mut iterations, wrenches: None };
    let e = pool.install(|| batch.solve_range(0..n, &settings, out)).unwrap_err();
    assert_eq!(e.field, "mu[4, 1]");
}
