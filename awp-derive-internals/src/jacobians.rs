//! The partial derivatives of the equations of motion and of the markers'
//! Jacobians, differentiated symbolically once the equations are derived:
//! what exact Jacobians need at run time (the implicit integrator's and
//! the static equilibrium's Newton iterations, the linearisation).
//!
//! With M(q)·q̈ + h(q, q̇) = Q and a force f at a marker entering Q as
//! Jᵀ·f: ∂(M·a + h)/∂q = Σ_k ∂M/∂q_k·a (column k) + ∂h/∂q, and
//! ∂(Jᵀ·f)/∂q needs ∂J/∂q_k; the marker velocity's ∂v/∂q = Σ_j ∂J_j/∂q·q̇_j
//! comes from the same derivatives.

use awp_sym::Id;

use crate::mechanics::{Equations, Vec3};
use crate::resolved::Model;

/// The derivatives, as nodes of the model's graph.
pub struct Derivatives {
    /// `[k][i][j]` = ∂M_ij/∂q_k (the full symmetric matrix for each k).
    pub mass_matrix: Vec<Vec<Vec<Id>>>,
    /// `[i][k]` = ∂h_i/∂q_k.
    pub bias_q: Vec<Vec<Id>>,
    /// `[i][k]` = ∂h_i/∂q̇_k.
    pub bias_qd: Vec<Vec<Id>>,
    /// Per marker, `[k][j]` = ∂(column j of J)/∂q_k.
    pub marker_jacobians: Vec<Vec<Vec<Vec3>>>,
}

/// Differentiates M, h and every marker's Jacobian by q (and h by q̇).
pub fn derive(model: &mut Model, eq: &Equations) -> Derivatives {
    let n = model.n();
    let q: Vec<u32> = (0..n).map(|k| model.q_symbol(k)).collect();
    let qd: Vec<u32> = (0..n).map(|k| model.qd_symbol(k)).collect();
    let g = &mut model.graph;
    // M's entry (j, i) is the node of (i, j), and derivatives are memoised
    // per node: each ∂M/∂q_k comes out symmetric, each entry once.
    let mass_matrix = q
        .iter()
        .map(|&s| {
            eq.mass_matrix
                .iter()
                .map(|row| row.iter().map(|&e| g.diff(e, s)).collect())
                .collect()
        })
        .collect();
    let jacobian_of = |g: &mut awp_sym::Graph, f: &[Id], by: &[u32]| -> Vec<Vec<Id>> {
        f.iter()
            .map(|&e| by.iter().map(|&s| g.diff(e, s)).collect())
            .collect()
    };
    let bias_q = jacobian_of(g, &eq.bias, &q);
    let bias_qd = jacobian_of(g, &eq.bias, &qd);
    let marker_jacobians = eq
        .markers
        .iter()
        .map(|m| {
            q.iter()
                .map(|&s| {
                    m.jacobian
                        .iter()
                        .map(|col| col.map(|e| g.diff(e, s)))
                        .collect()
                })
                .collect()
        })
        .collect();
    Derivatives {
        mass_matrix,
        bias_q,
        bias_qd,
        marker_jacobians,
    }
}
