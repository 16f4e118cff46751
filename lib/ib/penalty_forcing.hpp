// The fluid side of the feedback coupling of the flaps, implicit in the fluid
// velocity. The force density the flaps exert on the fluid is
//     f = S G,   G = eps [ beta1 I + beta2 (J u** - V) ],   u** = u* + dt S G,
// (per unit length, with eps = rho_1 / (rho_f L), V = X_t^{n+1} the flaps'
// velocity after their step, I the integrated slip). With the fluid velocity
// taken at the end of the forcing (J u**) instead of explicitly (J u*), the
// penalty does not limit dt however large |beta2| is: G solves
//     (I - dt eps beta2 J S) G = eps [ beta1 I + beta2 (J u* - V) ],
// by Richardson iteration preconditioned with the row sums of its matrix, as
// the wall's direct forcing (ib/direct_forcing.hpp), to a relative tolerance
// or a number of iterations. Each iteration: one spreading, one interpolation.
//
// With SetDirect(true) (-coupling_penalty_direct) the same system is solved
// exactly instead: with D = diag(ds) and B the Gram matrix of the points
// (J S G = B D G; IBTransfer::AppendGram),
//     (D + alpha D B D) G = D c0,   alpha = -dt eps beta2 > 0,
// symmetric positive definite, assembled from the 1-D weights on every rank
// (no communication) and factored by Eigen's sparse LDL^T once per set of
// points and alpha (each pass of a sub-iterated step reuses it). Then one
// spreading and one interpolation, which also give the residual. The
// Richardson iteration converges slowly in the modes that alternate from
// point to point (nearly in the null space of J S), so that a few tens of
// iterations leave them damped; the direct solve does not.
//
// With SetGramIterations(true) (chosen by the sub-iterated coupling, which
// applies the forcing many times per set of points) the same Richardson
// iteration runs on the Gram matrix instead of the grid: J S dG = B D dG, so
// that each iteration is a sparse product (replicated, no communication) and
// the force is spread once at the end, followed by one interpolation. Up to
// round-off it gives the same G, u** and J u** as the transfers.
#pragma once

#include <memory>
#include <vector>

#include "ib/sparse_ldlt.hpp"
#include "ib/transfer.hpp"

namespace rf {

class PenaltyForcing {
 public:
  PenaltyForcing() = default;
  PenaltyForcing(const PenaltyForcing &) = delete;
  PenaltyForcing &operator=(const PenaltyForcing &) = delete;
  ~PenaltyForcing();
  PetscErrorCode Create(const StaggeredGrid &g);

  // Points [0, N) of T (all flaps, concatenated): ds their weights, V their
  // velocity, I their integrated slip (2N each). On return u*, v* include the
  // force, G (2N) holds it and W (2N) = J u** the fluid velocity at the points.
  PetscErrorCode Apply(const IBTransfer &T, const std::vector<double> &ds, const std::vector<double> &V,
                       const std::vector<double> &I, double eps, double beta1, double beta2, double dt,
                       PetscInt max_iterations, double rtol, Vec ustar, Vec vstar, std::vector<double> *G,
                       std::vector<double> *W);
  // The exact solve instead of the iteration (max_iterations, rtol unused).
  void SetDirect(bool direct) { direct_ = direct; }
  // The Richardson iteration on B D instead of the grid (same result).
  void SetGramIterations(bool gram) { gram_iterations_ = gram; }
  PetscInt last_iterations = 0;  // 1 for the direct solve
  double last_residual = 0;

 private:
  // Assembles and factors D + alpha D B D for T's current points, unless done.
  PetscErrorCode Factor(const IBTransfer &T, const std::vector<double> &ds, double alpha);
  MPI_Comm comm_ = MPI_COMM_NULL;
  Vec fx_ = nullptr, fy_ = nullptr;
  std::vector<double> r_, c0_, dG_;
  bool direct_ = false;
  std::unique_ptr<SparseLDLT> solver_[2];  // u, v
  const IBTransfer *factored_for_ = nullptr;
  unsigned long factored_generation_ = 0;
  double factored_alpha_ = 0;
  // B D for T's current points (row-major, one per component), unless done:
  // the matrix of the Gram iteration, and of Factor().
  void AssembleBD(const IBTransfer &T, const std::vector<double> &ds);
  bool gram_iterations_ = false;
  using RowMajorSparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  RowMajorSparse BD_[2];
  const IBTransfer *bd_for_ = nullptr;
  unsigned long bd_generation_ = 0;
};

}  // namespace rf
