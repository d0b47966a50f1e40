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
    let (n, n_eq, m) = (p.n, p.p(), p.m());
    let mut scaling = Scaling::identity(st, m);
    let Some(mut kkt) = Kkt::<B>::new(p, st) else {
        return declined(0, DeclineReason::TooLarge);
    };
    if !kkt.factor(p, st, &scaling) {
        return declined(0, DeclineReason::SingularSystem);
    }
    // Every work vector in one allocation, by name.
    let mut pool = Vec::new();
    let Workspace {
        x,
        y,
        s,
        z,
        tx,
        ty,
        tz,
        zeros_n,
        zeros_p,
        zeros_m,
        neg_c,
        r_x,
        r_y,
        r_z,
        neg_rx,
        neg_ry,
        lambda,
        dx,
        dy,
        dz,
        ds,
        ds_a,
        dz_a,
        l_rs,
        bz,
        t1,
        t2,
    } = Workspace::new(&mut pool, n, n_eq, m);
    // Start: the least-squares points of CVXOPT's conelp, with W = I.
    kkt.solve_refined(p, st, &scaling, (zeros_n, &p.b, &p.h), (x, ty, tz), false);
    for (si, zi) in s.iter_mut().zip(tz.iter()) {
        *si = -zi;
    }
    shift_into_cone(st, s);
    for (nc, c) in neg_c.iter_mut().zip(&p.c) {
        *nc = -c;
    }
    kkt.solve_refined(p, st, &scaling, (neg_c, zeros_p, zeros_m), (tx, y, z), false);
    shift_into_cone(st, z);

    let norm_bh = amax(&p.b).max(amax(&p.h));
    let norm_c = amax(&p.c);
    let degree = st.cones.len() as f64;
    for it in 0..max_iter {
        // Residuals: r_x = c + A^T y + G^T z, r_y = A x - b, r_z = G x + s - h.
        r_x.copy_from_slice(&p.c);
        p.at_mul_add(y, r_x);
        p.gt_mul_add(z, r_x);
        p.a_mul(x, r_y);
        for (r, b) in r_y.iter_mut().zip(&p.b) {
            *r -= b;
        }
        p.g_mul(x, r_z);
        for ((r, si), hi) in r_z.iter_mut().zip(s.iter()).zip(&p.h) {
            *r += si - hi;
        }
        let pcost = dot(&p.c, x);
        let dcost = -dot(&p.b, y) - dot(&p.h, z);
        let gap = dot(s, z);
        let primal_ok = amax(r_y).max(amax(r_z)) <= tol * (1.0 + norm_bh + amax(x) + amax(s));
        let dual_ok = amax(r_x) <= tol * (1.0 + norm_c + amax(y) + amax(z));
        let cost_scale = pcost.abs().min(dcost.abs()).max(1.0);
        let gap_ok = (pcost - dcost).abs() <= tol * cost_scale && gap <= tol * cost_scale;
        if primal_ok && dual_ok && gap_ok {
            // The certificate: s and z strictly inside their cones, everything finite.
            let inside = st.cones.iter().all(|c| {
                let r = c.start..c.start + c.dim;
                if c.soc {
                    soc_norm(&s[r.clone()]).is_some() && soc_norm(&z[r]).is_some()
                } else {
                    s[c.start] > 0.0 && z[c.start] > 0.0
                }
            });
            if !(inside && x.iter().all(|v| v.is_finite())) {
                return declined(it, DeclineReason::NotCertified);
            }
            return DenseOutcome::Certified(Certified { x: x.to_vec(), iterations: it });
        }
        if !gap.is_finite() || amax(x) > 1e12 || amax(z) > 1e12 {
            return declined(it, DeclineReason::Diverged);
        }
        if !scaling.update(st, s, z) {
            return declined(it, DeclineReason::LeftCone);
        }
        if !kkt.factor(p, st, &scaling) {
            return declined(it, DeclineReason::SingularSystem);
        }
        scaling.apply(st, z, lambda, false);
        let mu = gap / degree;
        // Refine the combined direction once the iterates near the boundary.
        let refine = gap <= REFINE_BELOW * cost_scale;
        for (d, r) in neg_rx.iter_mut().zip(r_x.iter()) {
            *d = -r;
        }
        for (d, r) in neg_ry.iter_mut().zip(r_y.iter()) {
            *d = -r;
        }

        // Affine direction: r_s = -lambda o lambda, so lambda \ r_s = -lambda,
        // and bz = -r_z - W (lambda \ r_s) = -r_z + s.
        for ((b, r), si) in bz.iter_mut().zip(r_z.iter()).zip(s.iter()) {
            *b = -r + si;
        }
        kkt.solve_refined(p, st, &scaling, (neg_rx, neg_ry, bz), (dx, dy, dz_a), false);
        // ds = W (lambda \ r_s - W dz) = -s - W^2 dz.
        scaling.apply2(st, dz_a, t1, t2, false);
        for ((d, si), w2) in ds_a.iter_mut().zip(s.iter()).zip(t2.iter()) {
            *d = -si - w2;
        }
        let alpha_aff = max_step(st, s, ds_a).min(max_step(st, z, dz_a)).min(1.0);
        let sigma = (1.0 - alpha_aff).powi(3);

        // Combined: r_s = -lambda o lambda - (W^-1 ds_a) o (W dz_a) + sigma mu e.
        scaling.apply(st, ds_a, t1, true);
        scaling.apply(st, dz_a, t2, false);
        jordan(st, t1, t2, l_rs);
        jordan(st, lambda, lambda, t1);
        for (r, ll) in l_rs.iter_mut().zip(t1.iter()) {
            *r = -ll - *r;
        }
        for c in &st.cones {
            l_rs[c.start] += sigma * mu;
        }
        if !jordan_div(st, lambda, l_rs) {
            return declined(it, DeclineReason::LeftCone);
        }
        scaling.apply(st, l_rs, t1, false);
        for ((b, r), w) in bz.iter_mut().zip(r_z.iter()).zip(t1.iter()) {
            *b = -r - w;
        }
        kkt.solve_refined(p, st, &scaling, (neg_rx, neg_ry, bz), (dx, dy, dz), refine);
        // ds = W (lambda \ r_s - W dz).
        scaling.apply(st, dz, t1, false);
        for (t, l) in t1.iter_mut().zip(l_rs.iter()) {
            *t = l - *t;
        }
        scaling.apply(st, t1, ds, false);
        let alpha = (0.99 * max_step(st, s, ds).min(max_step(st, z, dz))).min(1.0);
        if !is_positive(alpha - 1e-10) {
            return declined(it, DeclineReason::Stalled);
        }
        for (v, d) in x.iter_mut().zip(dx.iter()) {
            *v += alpha * d;
        }
        for (v, d) in y.iter_mut().zip(dy.iter()) {
            *v += alpha * d;
        }
        for (v, d) in s.iter_mut().zip(ds.iter()) {
            *v += alpha * d;
        }
        for (v, d) in z.iter_mut().zip(dz.iter()) {
            *v += alpha * d;
        }
    }
    // As the loop counts: the last iteration's index.
    declined(max_iter.saturating_sub(1), DeclineReason::NotConverged)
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
