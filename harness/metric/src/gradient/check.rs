//! Every derivative a [`Gradients`] gives, against a central finite
//! difference of the solver itself: the problem's datum moved by `+-h`, the
//! problem solved again, `(eta(+h) - eta(-h)) / 2h`. Directions move on the
//! unit sphere as the gradients define them (a normal by the smallest
//! rotation, with the tangent hint at the frame's `t`; a tangent about the
//! normal; the task's direction renormalised). What the tests, and anyone
//! who doubts a number, compare with.

use nalgebra::{Isometry3, Translation3, Vector3};

use crate::contact::{contact_frame, Component, ContactModel, Friction, COMPONENT_NAMES};
use crate::error::MetricError;
use crate::problem::GraspProblem;
use crate::screw::{Pitch, Screw};
use crate::settings::MetricSettings;
use crate::socp::MetricSolver;

use super::report::{ContactGradient, Gradients};

/// One derivative and its finite-difference estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct FiniteDifference {
    /// The datum, as a problem-file path (`finger[0].position[2]`,
    /// `environment[1].normal.o`, `task.pitch`, ...).
    pub parameter: String,
    /// What the gradients say.
    pub reported: f64,
    /// The estimate: with [`FdSolve::Refined`] Richardson's extrapolation
    /// `(4 D(h/2) - D(h)) / 3` of the central differences `D(h) = (eta(+h) -
    /// eta(-h)) / 2h` (error of order `h^4`); with [`FdSolve::Plain`] Ridders'
    /// extrapolation of central differences from `h` down to `h / 128`
    /// (the tableau entry with the smallest error estimate, so neither the
    /// solver's error at small steps nor the curvature at large ones
    /// decides it). `None` when a moved problem has no optimum.
    pub estimate: Option<f64>,
    /// `h`, in the datum's unit.
    pub step: f64,
    /// The estimate's own error: Ridders' for [`FdSolve::Plain`] (raised to
    /// the solver's noise over the step), `|D(h/2) - D(h)| / 3` for
    /// [`FdSolve::Refined`] (the error of `D(h/2)`, a bound on the
    /// extrapolation's; infinite when a moved optimum could not be refined). Where the curvature is extreme or the solver's
    /// error large it exceeds the tolerance, and the estimate says nothing
    /// at that tolerance.
    pub uncertainty: f64,
}

impl FiniteDifference {
    /// Whether the two agree to `rel` relative or `abs` absolute.
    #[must_use]
    pub fn agrees(&self, rel: f64, abs: f64) -> bool {
        self.estimate.is_some_and(|e| (self.reported - e).abs() <= abs.max(rel * e.abs()))
    }
}

/// How each moved problem's `eta` is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FdSolve {
    /// The solver's `eta` at its tolerance (clarabel reaches about 1e-12
    /// relative at a tolerance of 1e-12; the dense method stops at the
    /// tolerance itself).
    Plain,
    /// The solver's optimum refined on its active set
    /// ([`Gradients::eta_refined`], machine precision), the plain `eta` where
    /// it is not refined (a degenerate moved problem).
    Refined,
}

/// Central differences with step `step` (relative to each datum's scale:
/// `max(|value|, 1)` for forces and moments, the value itself for friction
/// coefficients, 1 m and 1 rad for positions and directions) for every
/// number `gradients` gives at `problem`, each moved problem solved with
/// `settings` as `how` says. With [`FdSolve::Plain`] give the largest step
/// (1e-3 with a tolerance of 1e-12: clarabel answers within about 1e-11
/// relative there); with [`FdSolve::Refined`] 1e-5 (the refined `eta` is
/// within about 1e-13 of its scale).
pub fn finite_differences(
    problem: &GraspProblem,
    gradients: &Gradients,
    settings: &MetricSettings,
    step: f64,
    how: FdSolve,
) -> Result<Vec<FiniteDifference>, MetricError> {
    let mut fd = Fd { solver: MetricSolver::new(settings.clone())?, problem, how, out: Vec::new() };
    let n_fingers = problem.fingers.len();
    for (ci, g) in gradients.fingers.iter().chain(&gradients.environment).enumerate() {
        let (section, i) = if ci < n_fingers { ("finger", ci) } else { ("environment", ci - n_fingers) };
        fd.contact(&format!("{section}[{i}]"), ci, g, step)?;
    }
    fd.task(gradients, step)?;
    fd.manipulators(gradients, step)?;
    Ok(fd.out)
}

/// Ridders' method (the `dfridr` of Numerical Recipes) on the central
/// differences of `eta` from step `h` down, by halves: the extrapolation
/// with the smallest error estimate, and that estimate, raised to the
/// solver's own noise at the step that gave it (`SOLVER_NOISE` of `|eta|`
/// in each solve, divided by the step: a datum whose step must be small
/// against a large `eta` cannot be resolved by plain solves); `None` when
/// a moved problem has no optimum.
fn ridders(
    eta: &mut dyn FnMut(f64) -> Result<Option<f64>, MetricError>,
    h: f64,
) -> Result<Option<(f64, f64)>, MetricError> {
    const LEVELS: usize = 8;
    const SHRINK: f64 = 2.0;
    let mut table = [[0.0; LEVELS]; LEVELS];
    let (mut best, mut error, mut step) = (f64::NAN, f64::INFINITY, h);
    let (mut best_step, mut scale) = (h, 1.0_f64);
    for i in 0..LEVELS {
        let (Some(a), Some(b)) = (eta(step)?, eta(-step)?) else { return Ok(None) };
        scale = scale.max(a.abs()).max(b.abs());
        table[0][i] = (a - b) / (2.0 * step);
        if i == 0 {
            best = table[0][0];
        }
        let mut factor = SHRINK * SHRINK;
        for j in 1..=i {
            table[j][i] = (table[j - 1][i] * factor - table[j - 1][i - 1]) / (factor - 1.0);
            factor *= SHRINK * SHRINK;
            let e = (table[j][i] - table[j - 1][i]).abs().max((table[j][i] - table[j - 1][i - 1]).abs());
            if e <= error {
                (error, best, best_step) = (e, table[j][i], step);
            }
        }
        if i > 0 && (table[i][i] - table[i - 1][i - 1]).abs() >= 2.0 * error {
            break; // the higher orders diverge: the solver's error took over
        }
        step /= SHRINK;
    }
    Ok(Some((best, error.max(SOLVER_NOISE * scale / best_step))))
}

/// The relative error of a plain solve's `eta` at a tolerance of 1e-12
/// (clarabel's, at reduced accuracy where it stops there: about 1e-11).
const SOLVER_NOISE: f64 = 1e-11;

struct Fd<'a> {
    solver: MetricSolver,
    problem: &'a GraspProblem,
    how: FdSolve,
    out: Vec<FiniteDifference>,
}

fn contact_mut(p: &mut GraspProblem, ci: usize) -> &mut crate::contact::Contact {
    let n = p.fingers.len();
    if ci < n {
        &mut p.fingers[ci]
    } else {
        &mut p.environment[ci - n]
    }
}

fn friction_mut(p: &mut GraspProblem, ci: usize) -> &mut Friction {
    match &mut contact_mut(p, ci).model {
        ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) => fr,
        _ => unreachable!("a frictional contact"),
    }
}

impl Fd<'_> {
    /// Records the central difference of moving the datum by `+-h` with `moved(problem, delta)`.
    fn central(
        &mut self,
        parameter: String,
        reported: Option<f64>,
        h: f64,
        moved: &dyn Fn(&mut GraspProblem, f64),
    ) -> Result<(), MetricError> {
        let Some(reported) = reported else { return Ok(()) };
        // a refined estimate from a moved optimum that could not be refined is no better than a plain one
        let mut all_refined = true;
        let mut eta = |delta: f64| -> Result<Option<f64>, MetricError> {
            let mut p = self.problem.clone();
            moved(&mut p, delta);
            Ok(match self.how {
                FdSolve::Plain => self.solver.solve(&p)?.eta(),
                FdSolve::Refined => {
                    let (s, g) = self.solver.solve_with_gradients(&p)?;
                    let refined = g.ok().and_then(|g| g.eta_refined);
                    all_refined &= refined.is_some();
                    refined.or(s.eta())
                }
            })
        };
        let (estimate, uncertainty) = match self.how {
            FdSolve::Refined => match (eta(h)?, eta(-h)?, eta(h / 2.0)?, eta(-h / 2.0)?) {
                // Richardson: (4 D(h/2) - D(h)) / 3 cancels the h^2 term
                (Some(a), Some(b), Some(c), Some(d)) => {
                    let (wide, narrow) = ((a - b) / (2.0 * h), (c - d) / h);
                    let error = if all_refined { (narrow - wide).abs() / 3.0 } else { f64::INFINITY };
                    (Some((4.0 * narrow - wide) / 3.0), error)
                }
                _ => (None, 0.0),
            },
            FdSolve::Plain => ridders(&mut eta, h)?.map_or((None, 0.0), |(e, u)| (Some(e), u)),
        };
        self.out.push(FiniteDifference { parameter, reported, estimate, step: h, uncertainty });
        Ok(())
    }

    fn contact(&mut self, at: &str, ci: usize, g: &ContactGradient, step: f64) -> Result<(), MetricError> {
        let c = self.problem.contacts().nth(ci).expect("contact ci").2.clone();
        let r = c.body_from_contact.rotation.to_rotation_matrix().into_inner();
        let (t, o, n, p) = (r.column(0).into_owned(), r.column(1).into_owned(), r.column(2).into_owned(), c.position());
        for k in 0..3 {
            let moved = move |q: &mut GraspProblem, d: f64| {
                let c = contact_mut(q, ci);
                c.body_from_contact.translation.vector[k] += d;
            };
            self.central(format!("{at}.position[{k}]"), g.position.map(|v| v[k]), step, &moved)?;
        }
        let frame = move |q: &mut GraspProblem, normal: Vector3<f64>, tangent: Vector3<f64>| {
            let f = contact_frame(p, normal, Some(tangent)).expect("a small turn keeps the frame valid");
            contact_mut(q, ci).body_from_contact = Isometry3::from_parts(Translation3::from(p), f.rotation);
        };
        for (axis, dir) in [("t", t), ("o", o)] {
            let reported = g.normal.map(|v| Vector3::from(v).dot(&dir));
            self.central(format!("{at}.normal.{axis}"), reported, step, &move |q, d| frame(q, n + dir * d, t))?;
        }
        let reported = g.tangent.map(|v| Vector3::from(v).dot(&o));
        self.central(format!("{at}.tangent.o"), reported, step, &move |q, d| frame(q, n, t + o * d))?;
        if let ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) = c.model {
            let h = step * fr.mu;
            self.central(format!("{at}.mu"), g.mu.flatten(), h, &move |q, d| friction_mut(q, ci).mu += d)?;
            let e = [fr.e_t, fr.e_o, fr.e_n_m];
            let reported = g.e.clone().flatten().unwrap_or_default();
            for (k, value) in reported.iter().enumerate() {
                let moved = move |q: &mut GraspProblem, d: f64| {
                    let f = friction_mut(q, ci);
                    *[&mut f.e_t, &mut f.e_o, &mut f.e_n_m][k] += d;
                };
                // e_n is a length: its step on the scale of the ellipse's other entries
                let h = step * if k == 2 { e[k].max(0.1) } else { e[k] };
                self.central(format!("{at}.e[{k}]"), Some(*value), h, &moved)?;
            }
            if let Some(sigma) = fr.sigma_m.filter(|s| *s > 0.0) {
                let moved = move |q: &mut GraspProblem, d: f64| {
                    let f = friction_mut(q, ci);
                    f.sigma_m = Some(sigma + d);
                };
                self.central(format!("{at}.sigma"), g.sigma.flatten(), step * sigma.max(0.1 * fr.e_n_m), &moved)?;
            }
        }
        if let Some(max) = c.fn_max_n {
            let moved = move |q: &mut GraspProblem, d: f64| contact_mut(q, ci).fn_max_n = Some(max + d);
            self.central(format!("{at}.fn_max"), g.fn_max.flatten(), step * max.abs().max(1.0), &moved)?;
        }
        if let Some(min) = c.fn_min_n {
            let moved = move |q: &mut GraspProblem, d: f64| contact_mut(q, ci).fn_min_n = Some(min + d);
            self.central(format!("{at}.fn_min"), g.fn_min.flatten(), step * min.abs().max(1.0), &moved)?;
        }
        if let ContactModel::Fixed(components) = c.model {
            self.support(at, ci, g, &components, step)?;
        }
        Ok(())
    }

    fn support(
        &mut self,
        at: &str,
        ci: usize,
        g: &ContactGradient,
        components: &[Component; 6],
        step: f64,
    ) -> Result<(), MetricError> {
        for (k, comp) in components.iter().enumerate() {
            let name = COMPONENT_NAMES[k];
            let set = move |q: &mut GraspProblem, value: Component| {
                if let ContactModel::Fixed(comps) = &mut contact_mut(q, ci).model {
                    comps[k] = value;
                }
            };
            match *comp {
                Component::Value(v) => {
                    let reported = g.held.get(name).copied().flatten();
                    let moved = move |q: &mut GraspProblem, d: f64| set(q, Component::Value(v + d));
                    self.central(format!("{at}.{name}"), reported, step * v.abs().max(1.0), &moved)?;
                }
                Component::Boxed { min, max } => {
                    let reported = g.bounds.get(name).copied().flatten();
                    if min.is_finite() {
                        let moved = move |q: &mut GraspProblem, d: f64| set(q, Component::Boxed { min: min + d, max });
                        let h = step * min.abs().max(1.0);
                        self.central(format!("{at}.bounds.{name}[0]"), reported.map(|b| b[0]), h, &moved)?;
                    }
                    if max.is_finite() {
                        let moved = move |q: &mut GraspProblem, d: f64| set(q, Component::Boxed { min, max: max + d });
                        let h = step * max.abs().max(1.0);
                        self.central(format!("{at}.bounds.{name}[1]"), reported.map(|b| b[1]), h, &moved)?;
                    }
                }
                Component::Free | Component::Helical { .. } => {}
            }
        }
        Ok(())
    }

    fn task(&mut self, g: &Gradients, step: f64) -> Result<(), MetricError> {
        let task = self.problem.task;
        let l = task.direction.into_inner();
        let seed = if l.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let a = (seed - l * l.dot(&seed)).normalize();
        let b = l.cross(&a);
        for (axis, dir) in [("a", a), ("b", b)] {
            let reported = g.task.direction.map(|v| Vector3::from(v).dot(&dir));
            let moved = move |q: &mut GraspProblem, d: f64| {
                q.task = Screw::new(l + dir * d, task.point_m, task.pitch).expect("a small turn");
            };
            self.central(format!("task.direction.{axis}"), reported, step, &moved)?;
        }
        if let Pitch::Finite(h) = task.pitch {
            for k in 0..3 {
                let moved = move |q: &mut GraspProblem, d: f64| q.task.point_m[k] += d;
                self.central(format!("task.point[{k}]"), g.task.point.map(|v| v[k]), step, &moved)?;
            }
            let moved = move |q: &mut GraspProblem, d: f64| q.task.pitch = Pitch::Finite(h + d);
            self.central("task.pitch".into(), g.task.pitch.flatten(), step, &moved)?;
        }
        let ext = self.problem.external.to_vector();
        let h = step * ext.amax().max(1.0);
        for k in 0..6 {
            let moved = move |q: &mut GraspProblem, d: f64| {
                let mut v = q.external.to_vector();
                v[k] += d;
                q.external = crate::screw::Wrench::from_vector(&v);
            };
            self.central(format!("external[{k}]"), g.external_wrench.map(|v| v[k]), h, &moved)?;
        }
        Ok(())
    }

    fn manipulators(&mut self, g: &Gradients, step: f64) -> Result<(), MetricError> {
        for (mi, mg) in g.manipulators.iter().enumerate() {
            let m = self.problem.manipulators[mi].clone();
            for q in 0..m.joints() {
                let at = format!("manipulator[{mi}]");
                let (lo, hi, grav) = (m.torque_min_nm[q], m.torque_max_nm[q], m.gravity_torque_nm[q]);
                if lo.is_finite() {
                    let moved = move |p: &mut GraspProblem, d: f64| p.manipulators[mi].torque_min_nm[q] = lo + d;
                    let reported = mg.torque_min.as_ref().map(|v| v[q]);
                    self.central(format!("{at}.torque_min[{q}]"), reported, step * lo.abs().max(1.0), &moved)?;
                }
                if hi.is_finite() {
                    let moved = move |p: &mut GraspProblem, d: f64| p.manipulators[mi].torque_max_nm[q] = hi + d;
                    let reported = mg.torque_max.as_ref().map(|v| v[q]);
                    self.central(format!("{at}.torque_max[{q}]"), reported, step * hi.abs().max(1.0), &moved)?;
                }
                let moved = move |p: &mut GraspProblem, d: f64| p.manipulators[mi].gravity_torque_nm[q] = grav + d;
                let reported = mg.gravity_torque.as_ref().map(|v| v[q]);
                self.central(format!("{at}.gravity_torque[{q}]"), reported, step * grav.abs().max(1.0), &moved)?;
                for row in 0..6 {
                    let moved = move |p: &mut GraspProblem, d: f64| p.manipulators[mi].jacobian[(row, q)] += d;
                    let reported = mg.jacobian.as_ref().map(|j| j[row][q]);
                    self.central(format!("{at}.jacobian[{row}][{q}]"), reported, step, &moved)?;
                }
            }
        }
        Ok(())
    }
}
