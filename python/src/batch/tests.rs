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
