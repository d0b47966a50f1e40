//! What the gradient tests share: every derivative of a problem checked
//! against two independent finite-difference estimates of the solver
//! itself, and random problems that exercise every kind of datum.
#![allow(dead_code)]

use grasp_metric::prelude::*;
use grasp_metric::{finite_differences, FdSolve, FiniteDifference, Gradients};
use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;

/// The acceptance tolerance: 1e-4 relative or 1e-6 absolute.
pub const REL: f64 = 1e-4;
pub const ABS: f64 = 1e-6;

/// Step of the plain estimate (relative to each datum's scale), solved at
/// 1e-12 (clarabel answers within about 1e-11 relative there): Ridders'
/// extrapolation of central differences from h down to h / 128.
pub const PLAIN_STEP: f64 = 1e-3;

/// Step of the refined estimate (each moved optimum refined to machine
/// precision on its active set): Richardson's extrapolation of the central
/// differences at h and h / 2.
pub const REFINED_STEP: f64 = 1e-5;

/// How one problem's derivatives compared.
#[derive(Debug, Default)]
pub struct Checked {
    /// Derivatives compared (each against both estimates).
    pub derivatives: usize,
    /// The largest |reported - estimate| / max(ABS, REL |estimate|) over both.
    pub worst: f64,
    /// Derivatives that neither estimate resolves (each one's own error
    /// exceeds the tolerance: extreme curvature next to a kink).
    pub unresolved: usize,
    /// Disagreements, as text.
    pub failures: Vec<String>,
    /// Per kind of datum, the derivatives compared that are not zero.
    pub nonzero: std::collections::BTreeMap<String, usize>,
}

/// Compares every derivative with both estimates of it: each estimate
/// whose own error is within the tolerance must agree; a derivative that
/// neither resolves is counted as unresolved.
fn compare(out: &mut Checked, label: &str, plain: &[FiniteDifference], refined: &[FiniteDifference]) {
    for (p, r) in plain.iter().zip(refined) {
        assert_eq!(p.parameter, r.parameter);
        let mut resolved = false;
        for (what, f) in [("plain", p), ("refined", r)] {
            let Some(e) = f.estimate else {
                out.failures.push(format!("{label}: {} ({what}): a moved problem has no optimum", f.parameter));
                continue;
            };
            let tolerance = ABS.max(REL * e.abs());
            if f.uncertainty > tolerance {
                continue;
            }
            resolved = true;
            let ratio = (f.reported - e).abs() / tolerance;
            out.worst = out.worst.max(ratio);
            if ratio > 1.0 {
                out.failures.push(format!("{label}: {} reported {:e}, {what} estimate {e:e}", f.parameter, f.reported));
            }
        }
        out.unresolved += usize::from(!resolved);
    }
}

/// Solves `problem` with gradients and compares every derivative given with
/// the plain and the refined estimates. `None` when the solve is not
/// optimal.
pub fn check(label: &str, problem: &GraspProblem) -> Option<(Gradients, Checked)> {
    let mut solver = MetricSolver::new(MetricSettings::default()).unwrap();
    let (solution, gradients) = solver.solve_with_gradients(problem).unwrap();
    if !solution.is_optimal() {
        assert!(gradients.is_err(), "{label}: gradients without an optimum");
        return None;
    }
    let g = gradients.unwrap_or_else(|e| panic!("{label}: no gradients at an optimum: {e}"));
    let mut out = Checked::default();
    let tight = MetricSettings::default().with_tolerance(1e-12);
    let plain = finite_differences(problem, &g, &tight, PLAIN_STEP, FdSolve::Plain).unwrap();
    let refined = finite_differences(problem, &g, &MetricSettings::default(), REFINED_STEP, FdSolve::Refined).unwrap();
    out.derivatives = plain.len();
    for f in &plain {
        if f.reported.abs() > 1e-9 {
            *out.nonzero.entry(kind(&f.parameter)).or_default() += 1;
        }
    }
    compare(&mut out, label, &plain, &refined);
    Some((g, out))
}

/// What [`assert_all_agree`] counted.
#[derive(Debug, Default)]
pub struct Tally {
    pub optimal: usize,
    pub degenerate: usize,
    pub derivatives: usize,
    /// Derivatives neither estimate could resolve (see [`Checked::unresolved`]).
    pub unresolved: usize,
    /// Per kind of datum (`position`, `fn_max`, `torque_max`, ...), the
    /// derivatives compared whose value is not zero (above 1e-9).
    pub nonzero: std::collections::BTreeMap<String, usize>,
}

/// The kind of datum a parameter path names: its last field without indices.
pub fn kind(parameter: &str) -> String {
    let last = parameter.rsplit('.').find(|s| !matches!(*s, "t" | "o" | "a" | "b")).unwrap_or(parameter);
    let last = last.split('[').next().unwrap_or(last);
    if parameter.contains(".bounds.") {
        "bounds".into()
    } else if grasp_metric::COMPONENT_NAMES.contains(&last) {
        "held".into()
    } else if parameter.starts_with("task.") {
        format!("task.{last}")
    } else {
        last.into()
    }
}

/// Asserts that every derivative of every problem agrees with each
/// estimate that resolves it (see `compare`).
pub fn assert_all_agree<'a>(problems: impl IntoIterator<Item = (String, &'a GraspProblem)>) -> Tally {
    let mut tally = Tally::default();
    let mut failures = Vec::new();
    for (label, p) in problems {
        let Some((g, c)) = check(&label, p) else { continue };
        tally.optimal += 1;
        tally.degenerate += usize::from(g.degenerate.is_degenerate());
        tally.derivatives += c.derivatives;
        tally.unresolved += c.unresolved;
        for (k, v) in c.nonzero {
            *tally.nonzero.entry(k).or_default() += v;
        }
        failures.extend(c.failures);
    }
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
    tally
}

fn component() -> impl Strategy<Value = Component> {
    prop_oneof![
        Just(Component::Free),
        (-1.0..1.0f64).prop_map(Component::Value),
        (-3.0..0.0f64, 0.0..3.0f64).prop_map(|(min, max)| Component::Boxed { min, max }),
    ]
}

fn unit_vec() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-degenerate", |(x, y, z)| (x * x + y * y + z * z) > 0.05)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
}

fn point() -> impl Strategy<Value = Vector3<f64>> {
    (-0.2..0.2f64, -0.2..0.2f64, -0.2..0.2f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

/// Random problems with every datum a derivative exists for: fingers of
/// every model (anisotropic ellipses, torsion caps, normal-force bounds),
/// a manipulator on the first finger, a `fixed` support (free, held and
/// boxed components), sliding and sticking environment contacts, an
/// external wrench, and a task of finite or infinite pitch.
pub fn problem() -> impl Strategy<Value = GraspProblem> {
    let finger = (
        point(),
        unit_vec(),
        unit_vec(),
        0..3usize,
        (0.1..1.0f64, 0.5..2.0f64, 0.5..2.0f64, 0.01..0.08f64),
        prop::option::of(0.0005..0.01f64),
        (2.0..40.0f64, 0.0..0.3f64),
    );
    let env =
        (point(), unit_vec(), any::<bool>(), 0.1..1.0f64, (-1.0..1.0f64, -1.0..1.0f64, -20.0..20.0f64), 5.0..60.0f64);
    let manipulator = (prop::collection::vec(-1.0..1.0f64, 12), prop::collection::vec(-0.5..0.5f64, 2), 0.5..3.0f64);
    (
        (unit_vec(), point(), prop::option::of(-0.05..0.05f64)),
        prop::collection::vec(finger, 3..6),
        prop::collection::vec(env, 0..3),
        (unit_vec(), 0.0..1.0f64, unit_vec(), 0.0..0.1f64),
        (prop::collection::vec(component(), 6), any::<bool>()),
        prop::option::of(manipulator),
    )
        .prop_map(|((l, q, pitch), fingers, env, (f_dir, f_mag, m_dir, m_mag), (comps, with_support), arm)| {
            let pitch = pitch.map_or(Pitch::Infinite, Pitch::Finite);
            let mut p = GraspProblem::new(Screw::new(l, q, pitch).unwrap());
            p.fingers = fingers
                .into_iter()
                .enumerate()
                .map(|(i, (pt, n, hint, kind, (mu, e_t, e_o, e_n), sigma, (fn_max, fn_min_frac)))| {
                    let fr = Friction { mu, e_t, e_o, e_n_m: e_n, sigma_m: sigma.filter(|_| kind == 0) };
                    let model = match kind {
                        0 => ContactModel::Sfce(fr),
                        1 => ContactModel::Pcwf(fr),
                        _ => ContactModel::Frictionless,
                    };
                    let frame = contact_frame(pt, n, Some(hint)).or_else(|_| contact_frame(pt, n, None)).unwrap();
                    let c = Contact::new(format!("c{i}"), frame, model).with_fn_max(fn_max);
                    if i == 0 {
                        c.with_fn_min(fn_min_frac * fn_max)
                    } else {
                        c
                    }
                })
                .collect();
            p.environment = env
                .into_iter()
                .enumerate()
                .map(|(i, (pt, n, sliding, mu, (st, so, wn), fn_max))| {
                    let model = ContactModel::Pcwf(Friction::isotropic(mu, 1.0));
                    let c =
                        Contact::new(format!("e{i}"), contact_frame(pt, n, None).unwrap(), model).with_fn_max(fn_max);
                    if sliding {
                        c.with_mode(ContactMode::Sliding { slip: [st + 0.05, so, wn] })
                    } else {
                        c
                    }
                })
                .collect();
            if with_support {
                let comps: [Component; 6] = comps.try_into().unwrap();
                p.environment.push(Contact::new(
                    "support",
                    contact_frame(q, l, None).unwrap(),
                    ContactModel::Fixed(comps),
                ));
            }
            p.external = Wrench::new(f_dir * f_mag, m_dir * m_mag);
            if let Some((jac, g, limit)) = arm {
                p.manipulators.push(Manipulator {
                    finger: 0,
                    jacobian: DMatrix::from_column_slice(6, 2, &jac),
                    gravity_torque_nm: DVector::from_column_slice(&g),
                    torque_min_nm: DVector::from_column_slice(&[-limit, f64::NEG_INFINITY]),
                    torque_max_nm: DVector::from_column_slice(&[limit, limit]),
                });
            }
            p
        })
}
