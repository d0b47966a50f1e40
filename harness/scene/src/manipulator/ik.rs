//! `follow = "ik"`: the joint coordinates that keep the fingertip at its
//! contact, by damped least squares within the joints' limits
//! (Levenberg-Marquardt: a step that does not reduce the residual is retried
//! with more damping), warm-started by the caller.

use nalgebra::{DMatrix, DVector, Isometry3};

use super::chain::{configuration, point_twist, Axis};

/// `follow = "ik"`: the damping `lambda` of the damped least squares step
/// `dq = J^T (J J^T + lambda^2 I)^-1 e` (m, the unit of `J`'s position rows);
/// the smallest, raised while steps fail (see [`IK_MAX_RETRIES`]).
pub const IK_DAMPING: f64 = 1e-3;
/// `follow = "ik"`: at most this many steps per pose.
pub const IK_MAX_ITERATIONS: usize = 1000;
/// `follow = "ik"`: the iteration stops once the residual is below this (m),
/// well inside `IK_TOLERANCE_M`, so that the angles are converged.
const IK_CONVERGED_M: f64 = 1e-13;
/// `follow = "ik"`: a step that does not reduce the residual is retried with
/// ten times the damping at most this many times.
pub const IK_MAX_RETRIES: usize = 12;
/// `follow = "ik"`: one step changes no joint coordinate by more than this (rad, or m for a prismatic joint).
const IK_MAX_STEP_RAD: f64 = 0.2;

/// What the solve reads of a manipulator: its home axes, the fingertip in
/// the last link's home frame, and the joints' limits.
pub(super) struct Reach<'a> {
    pub home: &'a [Axis],
    pub home_from_tip: &'a Isometry3<f64>,
    pub angle_min_rad: &'a DVector<f64>,
    pub angle_max_rad: &'a DVector<f64>,
}

impl Reach<'_> {
    /// The world frame of the fingertip at `angles`.
    pub(super) fn fingertip(&self, angles: &DVector<f64>) -> Isometry3<f64> {
        let c = configuration(self.home, angles);
        c.link_frames.last().copied().unwrap_or_else(Isometry3::identity) * *self.home_from_tip
    }

    /// The residual of the fingertip against `target`: position (world, m),
    /// and for chains of six or more joints the orientation error (rad).
    fn error(&self, angles: &DVector<f64>, target: &Isometry3<f64>) -> DVector<f64> {
        let tip = self.fingertip(angles);
        let dp = target.translation.vector - tip.translation.vector;
        if self.home.len() < 6 {
            DVector::from_column_slice(dp.as_slice())
        } else {
            let dr = (target.rotation * tip.rotation.inverse()).scaled_axis();
            DVector::from_iterator(6, dp.iter().chain(dr.iter()).copied())
        }
    }

    /// Damped least squares from `start` within the angle limits; the angles
    /// and the residual's norm. A joint at a limit that the step would push
    /// beyond it is held there for that step (its column dropped). A step
    /// that does not reduce the residual is retried with ten times the
    /// damping (Levenberg-Marquardt, at most [`IK_MAX_RETRIES`] times; the
    /// damping falls back by ten after each step taken, never below
    /// [`IK_DAMPING`]), so that out of reach the solve ends at the closest the
    /// chain comes (a local minimum of the residual).
    pub(super) fn solve(&self, start: &DVector<f64>, target: &Isometry3<f64>) -> (DVector<f64>, f64) {
        let k = self.home.len();
        let rows = if k < 6 { 3 } else { 6 };
        let mut q = start.clone();
        let mut e = self.error(&q, target);
        let mut lambda = IK_DAMPING;
        'steps: for _ in 0..IK_MAX_ITERATIONS {
            if e.norm() <= IK_CONVERGED_M {
                break;
            }
            let c = configuration(self.home, &q);
            let tip = (c.link_frames.last().copied().unwrap_or_else(Isometry3::identity) * *self.home_from_tip)
                .translation
                .vector;
            // world-frame Jacobian of the fingertip point (and the link's rotation)
            let mut jac = DMatrix::zeros(rows, k);
            for (i, a) in c.axes.iter().enumerate() {
                let (v, w) = point_twist(a, &tip);
                for r in 0..3 {
                    jac[(r, i)] = v[r];
                    if rows == 6 {
                        jac[(r + 3, i)] = w[r];
                    }
                }
            }
            for _ in 0..=IK_MAX_RETRIES {
                let dq = self.step(&q, &jac, &e, lambda);
                let next = (&q + &dq).zip_zip_map(self.angle_min_rad, self.angle_max_rad, |v, lo, hi| v.clamp(lo, hi));
                let e_next = self.error(&next, target);
                if e_next.norm() < e.norm() {
                    q = next;
                    e = e_next;
                    lambda = (lambda / 10.0).max(IK_DAMPING);
                    continue 'steps;
                }
                lambda *= 10.0;
            }
            // no progress: converged to rounding, or at the closest the chain comes
            break;
        }
        let residual = e.norm();
        (q, residual)
    }

    /// One damped least-squares step `dq = J^T (J J^T + lambda^2 I)^-1 e`,
    /// with the joints it would push past a limit held (their columns of `J`
    /// dropped), scaled so that no joint moves more than [`IK_MAX_STEP_RAD`].
    fn step(&self, q: &DVector<f64>, jac: &DMatrix<f64>, e: &DVector<f64>, lambda: f64) -> DVector<f64> {
        let (rows, k) = jac.shape();
        let mut held = vec![false; k];
        let mut dq = DVector::zeros(k);
        for _ in 0..=k {
            let mut j = jac.clone();
            for (i, h) in held.iter().enumerate() {
                if *h {
                    j.column_mut(i).fill(0.0);
                }
            }
            let jjt = &j * j.transpose() + DMatrix::identity(rows, rows) * (lambda * lambda);
            let Some(y) = jjt.cholesky().map(|ch| ch.solve(e)) else { break };
            dq = j.transpose() * y;
            let mut more = false;
            for i in 0..k {
                let pushes =
                    (q[i] <= self.angle_min_rad[i] && dq[i] < 0.0) || (q[i] >= self.angle_max_rad[i] && dq[i] > 0.0);
                if pushes && !held[i] {
                    held[i] = true;
                    more = true;
                }
            }
            if !more {
                break;
            }
        }
        let big = dq.amax();
        if big > IK_MAX_STEP_RAD {
            dq *= IK_MAX_STEP_RAD / big;
        }
        dq
    }
}
