// Direct forcing of two sets of Lagrangian points together (the wall's and
// the flaps'): force increments per unit length Fa, Fb such that
//     J (u + dt S F) = U_target   at the points of both sets,
// solved exactly (to a regularisation) instead of one set after the other.
// Where points of the two sets lie within a kernel width of each other (the
// flaps next to their clamps) the two conditions act on the same fluid; in
// turn, each undoes part of the other.
//
// The matrix of the system is J S over the points of both sets,
//     B_kl = sum over the grid of w_k w_l / (dx dy),   (J S F)_k = sum_l B_kl ds_l F_l,
// the same for u and for v apart from their weights; it is symmetric and
// positive semi-definite, and nearly singular where two points nearly
// coincide. Factor() assembles it from the 1-D weights (IBTransfer::AppendGram;
// replicated, no communication) with reg * diag(B) added, and factors it
// (sparse LDL^T, Eigen); Apply() solves B m = U_target - J u for m_l =
// dt ds_l F_l and adds dt S F to (u, v). reg damps the nearly singular modes
// (relative to the diagonal), leaving in them a slip of about reg times their
// share of the residual.
#pragma once

#include <memory>
#include <vector>

#include "ib/sparse_ldlt.hpp"
#include "ib/transfer.hpp"

namespace rf {

class JointForcing {
 public:
  // Assembles and factors B + reg diag(B) for the current points of a and b
  // (fixed within a step). reg = 0 is allowed (the unit test's exact solve).
  PetscErrorCode Factor(MPI_Comm comm, const IBTransfer &a, const IBTransfer &b, double reg);
  // Ua, Ub: the targets (2 na, 2 nb interleaved); dsa, dsb: the weights. On
  // return (u, v) hold u + dt S F, Fa and Fb the increments, and *residual the
  // largest |U_target - J u| before them.
  PetscErrorCode Apply(const IBTransfer &a, const std::vector<double> &dsa, const std::vector<double> &Ua,
                       const IBTransfer &b, const std::vector<double> &dsb, const std::vector<double> &Ub, double dt,
                       Vec u, Vec v, std::vector<double> *Fa, std::vector<double> *Fb, double *residual);
  // J u at the points of both sets, concatenated: a's 2 na values, then b's
  // 2 nb, u and v interleaved (the layout of Solve and SpreadIncrements).
  static PetscErrorCode Interpolate(const IBTransfer &a, const IBTransfer &b, Vec u, Vec v, std::vector<double> *J);
  // The two steps of Apply() on their own, for a residual that is not
  // U_target - J u (the Krylov corrections of the projected velocity,
  // run/simulation.cpp). Layout of r and m: a's 2 na values, then b's 2 nb,
  // u and v interleaved. Solve(): m = (B + reg diag(B))^-1 r, per component.
  void Solve(PetscInt na, PetscInt nb, const std::vector<double> &r, std::vector<double> *m) const;
  // Adds dt S F to (u, v) for m = dt ds F; Fa and Fb receive F.
  PetscErrorCode SpreadIncrements(const IBTransfer &a, const std::vector<double> &dsa, const IBTransfer &b,
                                  const std::vector<double> &dsb, double dt, const std::vector<double> &m, Vec u,
                                  Vec v, std::vector<double> *Fa, std::vector<double> *Fb) const;

 private:
  std::unique_ptr<SparseLDLT> solver_[2];  // u, v
  std::vector<GramEntry> entries_;
  std::vector<double> J_;
};

}  // namespace rf
