//! A small dense primal-dual interior-point method for the metric's SOCP,
//! tried before clarabel.
//!
//! The metric's problems are tiny (a door handle has 9 variables, a cuboid
//! 15) and clarabel spends most of a solve on per-iteration bookkeeping and a
//! sparse factorisation of a 20-40 row KKT system. This solver uses the
//! structure the assembly produces instead:
//!
//! - the task columns (`eta`) appear only in the equality rows and the
//!   objective;
//! - every other column appears in the rows of one contact only (its cone,
//!   its bounds, its joint torques), so `H = G^T W^-2 G` is block diagonal,
//!   one small block per contact, and the Newton system reduces to a dense
//!   system of `p + n_task` rows, `p` being the (projected) equality rows.
//!
//! It is Mehrotra's predictor-corrector with Nesterov-Todd scaling, started as
//! CVXOPT's `conelp` starts (least-squares points shifted into the cone), with
//! one step of iterative refinement of the combined direction once the
//! relative gap is below [`REFINE_BELOW`], and without a homogeneous
//! embedding: it cannot certify infeasibility or unboundedness. So it is only
//! trusted with a certificate: it returns [`DenseOutcome::Certified`] only
//! when the primal residual, the dual residual and the duality gap are all
//! within the tolerance, with `s` and `z` strictly inside their cones.
//! Anything else (a structure it does not handle, no convergence, a singular
//! system: see [`DeclineReason`]) is [`DenseOutcome::Declined`], with the
//! iterations spent, and the caller hands the same problem to clarabel, which
//! decides every other outcome.
//!
//! # Files
//! One concept per file: `problem` (the cone program and its products),
//! `structure` (the cones and the block structure of `H`), `scaling`
//! (Nesterov-Todd scaling), `cones` (cone algebra: Jordan product and
//! division, step length, initial shift), `dense` (fixed-size Cholesky and
//! LU), `kkt` (the factorised Newton system and its solve with refinement),
//! `workspace` (the loop's named work vectors). This file holds the entry
//! point [`solve`], its outcome, and the iteration loop.

mod cones;
mod dense;
mod kkt;
mod problem;
mod scaling;
mod structure;
mod workspace;

pub(crate) use problem::ConeProblem;

use cones::{jordan, jordan_div, max_step, shift_into_cone, soc_norm};
use kkt::Kkt;
use scaling::Scaling;
use structure::{Structure, MAX_B};
use workspace::Workspace;

/// An optimal primal point with its certificate checked.
pub(crate) struct Certified {
    /// The primal point (the task columns first).
    pub(crate) x: Vec<f64>,
    /// The dual point at it: `y` of `A x = b`, `z` and the slacks `s` of
    /// `G x + s = h` (what the gradients of `eta` read).
    pub(crate) y: Vec<f64>,
    pub(crate) z: Vec<f64>,
    pub(crate) s: Vec<f64>,
    /// Iterations (Newton steps) taken to reach it.
    pub(crate) iterations: u32,
}

/// How a dense solve ended: a certified optimum, or declined (the caller
/// hands the problem to clarabel) after some iterations.
pub(crate) enum DenseOutcome {
    /// The optimum, with its certificate.
    Certified(Certified),
    /// Not answered: clarabel decides.
    Declined {
        /// Iterations completed before the method gave up (0 when it never
        /// started; `max_iter - 1` when it ran out, as the loop counts them).
        iterations: u32,
        /// Why; the caller needs only the iterations, the reason is for
        /// diagnosis (and the tests).
        #[cfg_attr(not(test), allow(dead_code))]
        why: DeclineReason,
    },
}

/// Why the dense method declined a problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DeclineReason {
    /// Not the block structure the method relies on (see `Structure::new`).
    StructureNotTaken,
    /// A block of `H`, a cone or the reduced system larger than the fixed
    /// sizes of the Newton system.
    TooLarge,
    /// A block of `H` or the reduced system was numerically singular.
    SingularSystem,
    /// `s`, `z` or the scaled point `lambda` left the interior of the cone.
    LeftCone,
    /// The gap became non-finite or the iterates grew beyond `1e12`.
    Diverged,
    /// The step length fell below `1e-10`.
    Stalled,
    /// The tolerance was met, but `s` or `z` was not strictly inside its
    /// cone, or `x` was not finite: no certificate.
    NotCertified,
    /// `max_iter` iterations without meeting the tolerance.
    NotConverged,
}

/// `x > 0`, false for NaN.
#[inline]
fn is_positive(x: f64) -> bool {
    x > 0.0
}

/// The largest absolute entry (0 for an empty vector).
#[inline]
fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// `u^T v`.
#[inline]
fn dot(u: &[f64], v: &[f64]) -> f64 {
    u.iter().zip(v).map(|(a, b)| a * b).sum()
}

/// The relative gap below which the combined direction gets a refinement step.
const REFINE_BELOW: f64 = 1e-6;

/// Solves with at most `max_iter` iterations to the tolerance `tol`
/// (feasibility and gap, as clarabel's `tol_feas` and `tol_gap_*`).
pub(crate) fn solve(p: &ConeProblem, tol: f64, max_iter: u32) -> DenseOutcome {
    let Some(st) = Structure::new(p) else {
        return declined(0, DeclineReason::StructureNotTaken);
    };
    match st.blocks.iter().map(Vec::len).max().unwrap_or(0) {
        0..=4 => solve_with::<4>(p, &st, tol, max_iter),
        5..=MAX_B => solve_with::<MAX_B>(p, &st, tol, max_iter),
        _ => declined(0, DeclineReason::TooLarge),
    }
}

fn declined(iterations: u32, why: DeclineReason) -> DenseOutcome {
    DenseOutcome::Declined { iterations, why }
}

/// The iteration loop with blocks of `H` padded to `B x B`.
fn solve_with<const B: usize>(p: &ConeProblem, st: &Structure, tol: f64, max_iter: u32) -> DenseOutcome {
    let mut scaling = Scaling::identity(st, p.m());
    let Some(mut kkt) = Kkt::<B>::new(p, st) else {
        return declined(0, DeclineReason::TooLarge);
    };
    if !kkt.factor(p, st, &scaling) {
        return declined(0, DeclineReason::SingularSystem);
    }
    // Every work vector in one allocation, by name.
    let mut pool = Vec::new();
    let mut w = Workspace::new(&mut pool, p.n, p.p(), p.m());
    cold_start(p, st, &mut kkt, &scaling, &mut w);
    let norm_bh = amax(&p.b).max(amax(&p.h));
    let norm_c = amax(&p.c);
    for it in 0..max_iter {
        let (gap, cost_scale, converged) = residuals(p, &mut w, tol, norm_bh, norm_c);
        if converged {
            // The certificate: s and z strictly inside their cones, everything finite.
            if !(strictly_inside(st, w.s, w.z) && w.x.iter().all(|v| v.is_finite())) {
                return declined(it, DeclineReason::NotCertified);
            }
            let (x, y, z, s) = (w.x.to_vec(), w.y.to_vec(), w.z.to_vec(), w.s.to_vec());
            return DenseOutcome::Certified(Certified { x, y, z, s, iterations: it });
        }
        if !gap.is_finite() || amax(w.x) > 1e12 || amax(w.z) > 1e12 {
            return declined(it, DeclineReason::Diverged);
        }
        if !scaling.update(st, w.s, w.z) {
            return declined(it, DeclineReason::LeftCone);
        }
        if !kkt.factor(p, st, &scaling) {
            return declined(it, DeclineReason::SingularSystem);
        }
        // Refine the combined direction once the iterates near the boundary.
        let refine = gap <= REFINE_BELOW * cost_scale;
        if let Err(why) = step(p, st, &mut kkt, &scaling, &mut w, gap, refine) {
            return declined(it, why);
        }
    }
    // As the loop counts: the last iteration's index.
    declined(max_iter.saturating_sub(1), DeclineReason::NotConverged)
}

/// CVXOPT's starting point with `W = I`: the least-squares points of the
/// primal and the dual, shifted into the cone.
fn cold_start<const B: usize>(p: &ConeProblem, st: &Structure, kkt: &mut Kkt<B>, scaling: &Scaling, w: &mut Workspace) {
    kkt.solve_refined(p, st, scaling, (w.zeros_n, &p.b, &p.h), (w.x, w.ty, w.tz), false);
    for (si, zi) in w.s.iter_mut().zip(w.tz.iter()) {
        *si = -zi;
    }
    shift_into_cone(st, w.s);
    for (nc, c) in w.neg_c.iter_mut().zip(&p.c) {
        *nc = -c;
    }
    kkt.solve_refined(p, st, scaling, (w.neg_c, w.zeros_p, w.zeros_m), (w.tx, w.y, w.z), false);
    shift_into_cone(st, w.z);
}

/// The residuals `r_x = c + A^T y + G^T z`, `r_y = A x - b`,
/// `r_z = G x + s - h` into `w`; `(s^T z, the cost scale, whether the
/// primal and dual residuals and the gap are within the tolerance)`.
fn residuals(p: &ConeProblem, w: &mut Workspace, tol: f64, norm_bh: f64, norm_c: f64) -> (f64, f64, bool) {
    w.r_x.copy_from_slice(&p.c);
    p.at_mul_add(w.y, w.r_x);
    p.gt_mul_add(w.z, w.r_x);
    p.a_mul(w.x, w.r_y);
    for (r, b) in w.r_y.iter_mut().zip(&p.b) {
        *r -= b;
    }
    p.g_mul(w.x, w.r_z);
    for ((r, si), hi) in w.r_z.iter_mut().zip(w.s.iter()).zip(&p.h) {
        *r += si - hi;
    }
    let pcost = dot(&p.c, w.x);
    let dcost = -dot(&p.b, w.y) - dot(&p.h, w.z);
    let gap = dot(w.s, w.z);
    let primal_ok = amax(w.r_y).max(amax(w.r_z)) <= tol * (1.0 + norm_bh + amax(w.x) + amax(w.s));
    let dual_ok = amax(w.r_x) <= tol * (1.0 + norm_c + amax(w.y) + amax(w.z));
    let cost_scale = pcost.abs().min(dcost.abs()).max(1.0);
    let gap_ok = (pcost - dcost).abs() <= tol * cost_scale && gap <= tol * cost_scale;
    (gap, cost_scale, primal_ok && dual_ok && gap_ok)
}

/// `s` and `z` strictly inside every cone.
fn strictly_inside(st: &Structure, s: &[f64], z: &[f64]) -> bool {
    st.cones.iter().all(|c| {
        let r = c.start..c.start + c.dim;
        if c.soc {
            soc_norm(&s[r.clone()]).is_some() && soc_norm(&z[r]).is_some()
        } else {
            s[c.start] > 0.0 && z[c.start] > 0.0
        }
    })
}

/// One predictor-corrector step from the iterate in `w` at the scaling
/// `W` (and `kkt` factorised with it): the affine direction, the centering
/// `sigma = (1 - alpha_aff)^3`, the combined direction (refined when
/// `refine`), then the step of 0.99 of the largest that stays in the cone.
fn step<const B: usize>(
    p: &ConeProblem,
    st: &Structure,
    kkt: &mut Kkt<B>,
    scaling: &Scaling,
    w: &mut Workspace,
    gap: f64,
    refine: bool,
) -> Result<(), DeclineReason> {
    scaling.apply(st, w.z, w.lambda, false);
    let mu = gap / st.cones.len() as f64;
    for (d, r) in w.neg_rx.iter_mut().zip(w.r_x.iter()) {
        *d = -r;
    }
    for (d, r) in w.neg_ry.iter_mut().zip(w.r_y.iter()) {
        *d = -r;
    }

    // Affine direction: r_s = -lambda o lambda, so lambda \ r_s = -lambda,
    // and bz = -r_z - W (lambda \ r_s) = -r_z + s.
    for ((b, r), si) in w.bz.iter_mut().zip(w.r_z.iter()).zip(w.s.iter()) {
        *b = -r + si;
    }
    kkt.solve_refined(p, st, scaling, (w.neg_rx, w.neg_ry, w.bz), (w.dx, w.dy, w.dz_a), false);
    // ds = W (lambda \ r_s - W dz) = -s - W^2 dz.
    scaling.apply2(st, w.dz_a, w.t1, w.t2, false);
    for ((d, si), w2) in w.ds_a.iter_mut().zip(w.s.iter()).zip(w.t2.iter()) {
        *d = -si - w2;
    }
    let alpha_aff = max_step(st, w.s, w.ds_a).min(max_step(st, w.z, w.dz_a)).min(1.0);
    let sigma = (1.0 - alpha_aff).powi(3);

    // Combined: r_s = -lambda o lambda - (W^-1 ds_a) o (W dz_a) + sigma mu e.
    scaling.apply(st, w.ds_a, w.t1, true);
    scaling.apply(st, w.dz_a, w.t2, false);
    jordan(st, w.t1, w.t2, w.l_rs);
    jordan(st, w.lambda, w.lambda, w.t1);
    for (r, ll) in w.l_rs.iter_mut().zip(w.t1.iter()) {
        *r = -ll - *r;
    }
    for c in &st.cones {
        w.l_rs[c.start] += sigma * mu;
    }
    if !jordan_div(st, w.lambda, w.l_rs) {
        return Err(DeclineReason::LeftCone);
    }
    scaling.apply(st, w.l_rs, w.t1, false);
    for ((b, r), t) in w.bz.iter_mut().zip(w.r_z.iter()).zip(w.t1.iter()) {
        *b = -r - t;
    }
    kkt.solve_refined(p, st, scaling, (w.neg_rx, w.neg_ry, w.bz), (w.dx, w.dy, w.dz), refine);
    // ds = W (lambda \ r_s - W dz).
    scaling.apply(st, w.dz, w.t1, false);
    for (t, l) in w.t1.iter_mut().zip(w.l_rs.iter()) {
        *t = l - *t;
    }
    scaling.apply(st, w.t1, w.ds, false);
    let alpha = (0.99 * max_step(st, w.s, w.ds).min(max_step(st, w.z, w.dz))).min(1.0);
    if !is_positive(alpha - 1e-10) {
        return Err(DeclineReason::Stalled);
    }
    for (v, d) in w.x.iter_mut().zip(w.dx.iter()) {
        *v += alpha * d;
    }
    for (v, d) in w.y.iter_mut().zip(w.dy.iter()) {
        *v += alpha * d;
    }
    for (v, d) in w.s.iter_mut().zip(w.ds.iter()) {
        *v += alpha * d;
    }
    for (v, d) in w.z.iter_mut().zip(w.dz.iter()) {
        *v += alpha * d;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `max x_0` subject to `x_0 = x_1` and `x_1 <= 1`: one task column, one
    /// LP row.
    fn tiny_lp() -> ConeProblem {
        ConeProblem {
            n: 2,
            c: vec![-1.0, 0.0],
            a: vec![1.0, -1.0],
            b: vec![0.0],
            g_ptr: vec![0, 1],
            g_col: vec![1],
            g_val: vec![1.0],
            h: vec![1.0],
            n_lp: 1,
            socs: Vec::new(),
            n_free: 1,
        }
    }

    #[test]
    fn certifies_a_tiny_lp() {
        let DenseOutcome::Certified(c) = solve(&tiny_lp(), 1e-8, 40) else {
            panic!("declined");
        };
        assert!((c.x[0] - 1.0).abs() < 1e-6 && (c.x[1] - 1.0).abs() < 1e-6, "{:?}", c.x);
        assert!(c.iterations > 0);
    }

    #[test]
    fn declines_with_the_reason_and_the_iterations() {
        let reason = |p: &ConeProblem, max_iter| match solve(p, 1e-8, max_iter) {
            DenseOutcome::Declined { iterations, why } => (iterations, why),
            DenseOutcome::Certified(_) => panic!("certified"),
        };
        // Out of iterations: the loop's count (the last index).
        assert_eq!(reason(&tiny_lp(), 0), (0, DeclineReason::NotConverged));
        assert_eq!(reason(&tiny_lp(), 2), (1, DeclineReason::NotConverged));
        // No equality rows.
        let mut p = tiny_lp();
        (p.a, p.b) = (Vec::new(), Vec::new());
        assert_eq!(reason(&p, 40), (0, DeclineReason::StructureNotTaken));
        // A variable in no cone row that is not a task column.
        let mut p = tiny_lp();
        p.n_free = 0;
        assert_eq!(reason(&p, 40), (0, DeclineReason::StructureNotTaken));
    }
}
