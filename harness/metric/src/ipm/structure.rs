//! The block structure of the dense method's Newton system: the cones of `K`
//! and which columns of `G` each cone couples (one block of `H = G^T W^-2 G`
//! per group of coupled columns, one per contact in the metric's problems).

use super::problem::ConeProblem;

/// Fixed sizes, so that the inner loops have constant bounds (unrolled, no
/// bounds checks): a block of `H` has at most `B` columns (4 when no contact
/// has more than four variables, as in the paper's problems, else `MAX_B`: a
/// contact has at most six components), the projected equilibrium at most `P`
/// rows, a cone at most `D` rows. Smaller blocks are padded: zeros off the
/// diagonal, ones on it, zero right-hand sides, so the padding never reaches
/// the answer.
pub(super) const MAX_B: usize = 6;
pub(super) const P: usize = 6;
pub(super) const D: usize = 4;
/// The largest reduced system (`p + n_task` rows) the dense method takes.
pub(super) const Q: usize = 8;

/// One cone of `K`: its first row and dimension; each LP row is a cone of
/// dimension 1 with `soc == false`.
#[derive(Clone, Copy)]
pub(super) struct Cone {
    pub(super) start: usize,
    pub(super) dim: usize,
    pub(super) soc: bool,
}

/// The block structure of `H`.
pub(super) struct Structure {
    pub(super) cones: Vec<Cone>,
    /// Columns of each block, and the cones that touch it.
    pub(super) blocks: Vec<Vec<usize>>,
    pub(super) block_cones: Vec<Vec<usize>>,
    /// Position of each column in its block.
    pub(super) local: Vec<usize>,
}

impl Structure {
    /// `None` when the method does not take the problem: the cone dimensions
    /// do not add up to the rows of `G` (or `A` is not `p x n`), there are no
    /// equality rows, the columns in no cone row are not exactly the leading
    /// `n_free`, or a cone row has no variable.
    pub(super) fn new(p: &ConeProblem) -> Option<Self> {
        let n = p.n;
        let mut cones = Vec::with_capacity(p.n_lp + p.socs.len());
        for r in 0..p.n_lp {
            cones.push(Cone { start: r, dim: 1, soc: false });
        }
        let mut start = p.n_lp;
        for &d in &p.socs {
            cones.push(Cone { start, dim: d, soc: true });
            start += d;
        }
        if start != p.m() || p.p() == 0 || p.a.len() != p.p() * n || p.n_free > n {
            return None;
        }
        // Union-find over columns: the columns of one cone's rows share a block.
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut parent: Vec<usize> = (0..n).collect();
        let mut used = vec![false; n];
        let mut first_col = vec![usize::MAX; cones.len()];
        for (k, cone) in cones.iter().enumerate() {
            for r in cone.start..cone.start + cone.dim {
                for idx in p.g_ptr[r]..p.g_ptr[r + 1] {
                    let col = p.g_col[idx];
                    used[col] = true;
                    if first_col[k] == usize::MAX {
                        first_col[k] = col;
                    } else {
                        let (ra, rb) = (root(&mut parent, first_col[k]), root(&mut parent, col));
                        parent[ra] = rb;
                    }
                }
            }
        }
        // The free columns must be exactly the leading task columns.
        if (0..n).any(|col| used[col] == (col < p.n_free)) {
            return None;
        }
        let mut block_of_root = vec![usize::MAX; n];
        let mut blocks: Vec<Vec<usize>> = Vec::new();
        let mut local = vec![0; n];
        for (col, local_col) in local.iter_mut().enumerate().skip(p.n_free) {
            let r = root(&mut parent, col);
            if block_of_root[r] == usize::MAX {
                block_of_root[r] = blocks.len();
                blocks.push(Vec::new());
            }
            *local_col = blocks[block_of_root[r]].len();
            blocks[block_of_root[r]].push(col);
        }
        let mut block_cones = vec![Vec::new(); blocks.len()];
        for (k, &col) in first_col.iter().enumerate() {
            if col == usize::MAX {
                return None; // a cone row without a variable: leave it to clarabel
            }
            let r = root(&mut parent, col);
            block_cones[block_of_root[r]].push(k);
        }
        Some(Self { cones, blocks, block_cones, local })
    }
}

#[cfg(test)]
impl Structure {
    /// One LP row and one SOC of dimension 4, no variables: for the tests of
    /// the scaling and the cone algebra.
    pub(super) fn lp_row_and_soc4() -> Self {
        Self {
            cones: vec![Cone { start: 0, dim: 1, soc: false }, Cone { start: 1, dim: 4, soc: true }],
            blocks: Vec::new(),
            block_cones: Vec::new(),
            local: Vec::new(),
        }
    }
}
