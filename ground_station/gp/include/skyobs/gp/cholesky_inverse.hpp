// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::gp {

/// (L L^T)^-1 from the Cholesky factor L, in place on the lower triangle (LAPACK's potri):
///
///   U = L^-1       (invert_lower_triangular_in_place, trtri),
///   A^-1 = U^T U   (lower_transpose_times_lower_in_place, lauum).
///
/// Both steps are recursive on 2 x 2 block splits, so that the work, n^3 / 3 flops each, is
/// in Eigen's blocked triangular solves and rank updates on blocks of size n / 2, n / 4, ...;
/// against n^3 flops for a solve of L L^T X = I. The strictly upper triangle of `L` is
/// neither read nor written (it may hold anything). `workspace` needs at least
/// ceil(n / 2) x floor(n / 2) entries, and holds nothing on return; with it, nothing is
/// allocated. @pre L lower triangular with a nonzero diagonal (a Cholesky factor).
/// @throws std::invalid_argument if L is not square or workspace is too small.
void cholesky_inverse_in_place(Eigen::Ref<Eigen::MatrixXd> L,
                               Eigen::Ref<Eigen::MatrixXd> workspace);

/// U = L^-1 in place on the lower triangle of L; the strictly upper triangle is not touched.
/// The recursion splits L = [A 0; B C], so that L^-1 = [A^-1 0; -C^-1 B A^-1  C^-1]: B is
/// replaced by -C^-1 B A^-1 (two triangular solves with the blocks not yet inverted), then
/// A and C are inverted. @pre L lower triangular with a nonzero diagonal.
/// @throws std::invalid_argument if L is not square.
void invert_lower_triangular_in_place(Eigen::Ref<Eigen::MatrixXd> L);

/// U^T U in place on the lower triangle of a lower-triangular U (its strictly upper triangle
/// is not touched). With U = [A 0; B C]:
///   U^T U = [A^T A + B^T B   B^T C;  C^T B   C^T C],
/// so the lower block triangle is: A^T A (recursion) plus B^T B (rank update), C^T B (a
/// triangular product through `workspace`) and C^T C (recursion), in that order. `workspace`
/// as for cholesky_inverse_in_place. @throws std::invalid_argument on bad sizes.
void lower_transpose_times_lower_in_place(Eigen::Ref<Eigen::MatrixXd> U,
                                          Eigen::Ref<Eigen::MatrixXd> workspace);

}  // namespace skyobs::gp
