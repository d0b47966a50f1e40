//! The cuboid pivot and slide (docs/paper-tasks.md) against an independent
//! computation: polyhedral approximations of every friction cone, solved as
//! linear programs assembled here at full size (all six equilibrium rows,
//! every contact's own adjoint written out again), not through the library's
//! reduced SOCP assembly.
//!
//! For a friction cone `||u|| <= mu f_n` with `u = (f_t/e_t, f_o/e_o[, m_n/e_n])`:
//! - inner: `u = mu * sum_k beta_k v_k`, `f_n = sum_k beta_k`, `beta >= 0`, with
//!   `v_k` points ON the unit sphere (their hull lies inside the ball), so the
//!   LP value is a lower bound on `eta`;
//! - outer: `d_k . u <= mu f_n` for unit `d_k` (tangent half-spaces contain the
//!   ball), an upper bound.
//!
//! With nested point sets (a latitude-longitude grid refined by doubling) the
//! inner values never decrease and the outer values never increase, and they
//! squeeze `eta`.

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT};
use common::*;
use grasp_metric::prelude::*;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Unit vectors of a latitude-longitude grid with `n` latitude bands (3D) or
/// `4n` directions on the circle (2D). Grids for `n` and `2n` are nested.
fn directions(dim: usize, n: usize) -> Vec<Vec<f64>> {
    if dim == 2 {
        let m = 4 * n;
        return (0..m)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / m as f64;
                vec![a.cos(), a.sin()]
            })
            .collect();
    }
    let mut out = vec![vec![0.0, 0.0, 1.0], vec![0.0, 0.0, -1.0]];
    for i in 1..n {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..(2 * n) {
            let ph = std::f64::consts::PI * j as f64 / n as f64;
            out.push(vec![th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
        }
    }
    out
}

fn adjoint(c: &Contact) -> Matrix6<f64> {
    // Written out again on purpose: G = [[R, 0], [[p]x R, R]].
    let r = c.body_from_contact.rotation.to_rotation_matrix().into_inner();
    let p = c.body_from_contact.translation.vector;
    let px = Matrix3::new(0.0, -p.z, p.y, p.z, 0.0, -p.x, -p.y, p.x, 0.0);
    let mut g = Matrix6::zeros();
    g.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    g.fixed_view_mut::<3, 3>(3, 0).copy_from(&(px * r));
    g.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    g
}

#[derive(Clone, Copy, PartialEq)]
enum Approx {
    Inner,
    Outer,
}

/// Solves the polyhedral LP; `None` when the LP is infeasible.
fn polyhedral_eta(p: &GraspProblem, approx: Approx, n: usize) -> Option<f64> {
    // Variables: eta, then per contact its six wrench components (contact frame),
    // then (inner only) the cone weights beta.
    let contacts: Vec<&Contact> = p.fingers.iter().chain(p.environment.iter()).collect();
    let n_base = 1 + 6 * contacts.len();
    // Per contact: (index, cone dimension, directions, first beta column,
    // mu, the scaled components (component, scale)).
    let mut betas = Vec::new();
    let mut n_vars = n_base;
    for (ci, c) in contacts.iter().enumerate() {
        let (dim, fr) = match c.model {
            ContactModel::Sfce(f) => (3, f),
            ContactModel::Pcwf(f) => (2, f),
            _ => panic!("only frictional contacts in this test"),
        };
        let comps: Vec<(usize, f64)> =
            if dim == 3 { vec![(0, fr.e_t), (1, fr.e_o), (5, fr.e_n_m)] } else { vec![(0, fr.e_t), (1, fr.e_o)] };
        let d = directions(dim, n);
        let first = n_vars;
        if approx == Approx::Inner {
            n_vars += d.len();
        }
        betas.push((ci, dim, d, first, fr.mu, comps));
    }
    let (mut ri, mut cj, mut v, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0;
    // Equilibrium: sum G_i f_i - w eta = -f_ext (6 rows).
    let w = p.task.unit_wrench().to_vector();
    let ext = p.external.to_vector();
    for r in 0..6 {
        ri.push(r);
        cj.push(0);
        v.push(-w[r]);
        for (ci, c) in contacts.iter().enumerate() {
            let g = adjoint(c);
            for k in 0..6 {
                ri.push(r);
                cj.push(1 + 6 * ci + k);
                v.push(g[(r, k)]);
            }
        }
        b.push(-ext[r]);
    }
    row += 6;
    // Components that the model does not have are zero; inner cones tie u to beta.
    for (ci, dim, d, first, mu, comps) in &betas {
        let base = 1 + 6 * ci;
        let zero: &[usize] = if *dim == 3 { &[3, 4] } else { &[3, 4, 5] };
        for &k in zero {
            ri.push(row);
            cj.push(base + k);
            v.push(1.0);
            b.push(0.0);
            row += 1;
        }
        if approx == Approx::Inner {
            // u_j = comp_j / e_j = mu sum_k beta_k d_k[j]
            for (j, &(k, e)) in comps.iter().enumerate() {
                ri.push(row);
                cj.push(base + k);
                v.push(1.0 / e);
                for (m, dir) in d.iter().enumerate() {
                    ri.push(row);
                    cj.push(first + m);
                    v.push(-*mu * dir[j]);
                }
                b.push(0.0);
                row += 1;
            }
            // f_n = sum beta
            ri.push(row);
            cj.push(base + 2);
            v.push(1.0);
            for m in 0..d.len() {
                ri.push(row);
                cj.push(first + m);
                v.push(-1.0);
            }
            b.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    // Inequalities s = b - A x >= 0.
    for (ci, _, d, first, mu, comps) in &betas {
        let c = contacts[*ci];
        let base = 1 + 6 * ci;
        if let Some(max) = c.fn_max_n {
            ri.push(row);
            cj.push(base + 2);
            v.push(1.0);
            b.push(max);
            row += 1;
        }
        match approx {
            Approx::Inner => {
                for m in 0..d.len() {
                    ri.push(row);
                    cj.push(first + m);
                    v.push(-1.0);
                    b.push(0.0);
                    row += 1;
                }
            }
            Approx::Outer => {
                for dir in d {
                    // d . u - mu f_n <= 0
                    for (j, &(k, e)) in comps.iter().enumerate() {
                        ri.push(row);
                        cj.push(base + k);
                        v.push(dir[j] / e);
                    }
                    ri.push(row);
                    cj.push(base + 2);
                    v.push(-*mu);
                    b.push(0.0);
                    row += 1;
                }
            }
        }
    }
    let a = CscMatrix::new_from_triplets(row, n_vars, ri, cj, v);
    let mut q = vec![0.0; n_vars];
    q[0] = -1.0;
    let settings = DefaultSettingsBuilder::default().verbose(false).max_iter(400).build().unwrap();
    let cones = [ZeroConeT(n_eq), NonnegativeConeT(row - n_eq)];
    let mut solver = DefaultSolver::new(&CscMatrix::zeros((n_vars, n_vars)), &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved => Some(solver.solution.x[0]),
        SolverStatus::PrimalInfeasible => None,
        other => panic!("polyhedral LP ended with {other:?}"),
    }
}

fn check_sandwich(p: &GraspProblem, label: &str) {
    let s = solve(p, &MetricSettings::default()).unwrap();
    assert_eq!(*s.status(), MetricStatus::Optimal, "{label}");
    let eta = s.eta().unwrap();
    let tol = 1e-6 * (1.0 + eta.abs());
    let mut last_inner = f64::NEG_INFINITY;
    let mut last_outer = f64::INFINITY;
    for n in [4, 8, 16, 32] {
        let inner = polyhedral_eta(p, Approx::Inner, n).unwrap_or(f64::NEG_INFINITY);
        let outer = polyhedral_eta(p, Approx::Outer, n).expect("outer approximation is feasible when the SOCP is");
        assert!(inner <= eta + tol, "{label} n={n}: inner {inner} above eta {eta}");
        assert!(outer >= eta - tol, "{label} n={n}: outer {outer} below eta {eta}");
        assert!(inner >= last_inner - tol, "{label} n={n}: inner decreased {last_inner} -> {inner}");
        assert!(outer <= last_outer + tol, "{label} n={n}: outer increased {last_outer} -> {outer}");
        last_inner = inner;
        last_outer = outer;
    }
    eprintln!("{label}: inner {last_inner:.6} <= eta {eta:.6} <= outer {last_outer:.6}");
    let gap = (last_outer - last_inner) / (1.0 + eta.abs());
    assert!(gap < 1e-2, "{label}: polyhedral bounds [{last_inner}, {last_outer}] too loose around {eta}");
}

#[test]
fn pivot_matches_polyhedral_bounds() {
    for (alpha_deg, x_e) in [(10.0, 0.0), (30.0, 0.06), (50.0, 0.12), (80.0, 0.12)] {
        for task in [CuboidTask::Lift, CuboidTask::Lower] {
            let p = cuboid(f64::to_radians(alpha_deg), x_e, task);
            check_sandwich(&p, &format!("pivot {task:?} alpha={alpha_deg} x_E={x_e}"));
        }
    }
}

#[test]
fn slide_matches_polyhedral_bounds() {
    for (alpha_deg, x_e) in [(20.0, 0.06), (50.0, 0.12)] {
        for task in [CuboidTask::PlusX, CuboidTask::MinusX] {
            let p = cuboid(f64::to_radians(alpha_deg), x_e, task);
            let s = solve(&p, &MetricSettings::default()).unwrap();
            if *s.status() == MetricStatus::Optimal {
                check_sandwich(&p, &format!("slide {task:?} alpha={alpha_deg} x_E={x_e}"));
            } else {
                // Infeasible for the SOCP must be infeasible for the outer LP too.
                assert_eq!(*s.status(), MetricStatus::Infeasible);
                assert!(polyhedral_eta(&p, Approx::Inner, 16).is_none());
            }
        }
    }
}

#[test]
fn gravity_makes_lifting_harder_than_lowering_when_lifted() {
    let lift = solve(&cuboid(f64::to_radians(40.0), 0.12, CuboidTask::Lift), &MetricSettings::default()).unwrap();
    let lower = solve(&cuboid(f64::to_radians(40.0), 0.12, CuboidTask::Lower), &MetricSettings::default()).unwrap();
    // The weight's moment about the edge helps lowering (+y) and opposes lifting (-y).
    assert!(lower.eta().unwrap() > lift.eta().unwrap(), "lift {:?} lower {:?}", lift.eta(), lower.eta());
}

#[test]
fn edge_vertices_report_the_ground_normal() {
    let p = cuboid(f64::to_radians(30.0), 0.06, CuboidTask::Lift);
    let up_b = cuboid_rotation(f64::to_radians(30.0)).inverse() * Vector3::z();
    for e in &p.environment {
        assert!((e.normal() - up_b).norm() < 1e-12);
    }
}
