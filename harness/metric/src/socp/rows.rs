//! Which constraint of the problem each inequality row of an assembled
//! instance is: the assembly tags every non-negative row and every cone as
//! it writes them, so that a dual variable can be read as the multiplier of
//! a named bound (what the gradients of `eta` need), without a second copy
//! of the assembly's row order.

/// What one non-negative row constrains (`G_r x <= h_r`), in the problem's
/// terms. Contacts are indexed fingers first, then the environment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RowTag {
    /// `f_n >= 0` of a frictionless or sliding contact (no parameter).
    NormalForce { contact: usize },
    /// A boxed component of a `fixed` support below its `max`.
    BoxMax { contact: usize, component: usize },
    /// A boxed component of a `fixed` support above its `min`.
    BoxMin { contact: usize, component: usize },
    /// `f_n <= fn_max`.
    FnMax { contact: usize },
    /// `f_n >= fn_min`.
    FnMin { contact: usize },
    /// The torsion cap `sigma f_n - sign m_n >= 0` (`sign` is +1 or -1).
    TorsionCap { contact: usize, sign: i8 },
    /// `J^T f + g <= tau_max` of one joint.
    TorqueMax { manipulator: usize, joint: usize },
    /// `J^T f + g >= tau_min` of one joint.
    TorqueMin { manipulator: usize, joint: usize },
}

/// The rows' owners of one instance: every non-negative row's tag, in row
/// order, and the contact of every second-order cone, in cone order (its
/// rows are `(mu f_n, f_t / e_t, f_o / e_o[, m_n / e_n])`).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct RowOwners {
    pub(crate) nonneg: Vec<RowTag>,
    pub(crate) cones: Vec<usize>,
}
