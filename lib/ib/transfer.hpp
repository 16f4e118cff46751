// Immersed-boundary transfer between the staggered grid and Lagrangian points.
//
//   interpolation  U(X_k) = sum_ij u_ij phi((x_i - X_k)/dx) phi((y_j - Y_k)/dy),
//   spreading      f_ij  += sum_k F_k phi((x_i - X_k)/dx) phi((y_j - Y_k)/dy) ds_k / (dx dy),
// for u at the x-faces and v at the y-faces, with one set of weights computed
// per call of SetPoints(). They are adjoint:
//     sum_k U_k . F_k ds_k  ==  sum_ij u_ij . f_ij dx dy    (to round-off),
// since every point's support must lie in the uniform band of the grid, where
// the cell areas are dx dy (SetPoints() fails with a clear message otherwise).
// x is periodic: indices wrap.
//
// With the no-slip bottom (StaggeredGrid::no_slip_bottom: the wall at rest at
// y = 0) a support may cross the wall; a point must lie at Y >= 0 (a point
// below the wall is an error). Interpolation then reads the no-slip extension
// of the velocity, the fluid's own ghost values:
//     u(j = -1 - m) = -u(m)   (u at the y-centres (j + 1/2) dy),
//     v(j = -m) = -v(m), v(0) = 0 (v at the y-faces j dy, the wall face j = 0),
// a linear map of the unknowns u(j >= 0), v(j >= 1). Spreading is its exact
// transpose. Both are done once, on the 1-D y-weights right after they are
// computed: a weight on a node below the wall is folded onto the node's
// mirror with the reflection's sign, w(m) -= w(-1 - m) for u and w(m) -= w(-m)
// for v, and the weight on the wall face (where v is the wall's 0, not an
// unknown) is dropped. The folded stencils start at j >= 0 (u) and j >= 1 (v);
// the entries, Interpolate(), Spread(), RowSums() and AppendGram() all use
// them, so that the adjointness above holds as before. Consequences:
//  * interpolation is consistent with the fluid's boundary condition: a point
//    on the wall (Y = 0) interpolates exactly 0, the wall's velocity, and
//    spreads nothing; a shear flow u = c y, v = d y is interpolated exactly;
//  * the force of a folded weight acts on the mirror unknown with the opposite
//    sign, as the no-slip extension's transpose implies: the fluid receives
//    F ds times the sum of the point's folded y-weights (for u, 1 - 2 x its
//    kernel's weight below the wall), and the remainder is the part of the
//    force the wall takes up (all of it for a point on the wall). Merely
//    dropping the weights below the wall would instead interpolate from a
//    zero extension that is not the fluid's (a point on the wall would see a
//    velocity, a shear flow would be wrong, and the force meant for the ghost
//    fluid would vanish instead of reaching the mirror unknown), or, dropped
//    in spreading only, break the adjointness and with it the balance of the
//    forces' power sum_k U_k . F_k ds_k.
// Without the no-slip bottom (free slip at y = 0) nothing changes: every
// support must then lie in y >= 0.
//
// Lagrangian data are replicated on every rank. Each rank adds the contributions
// of the grid values it owns and one MPI_Allreduce completes the interpolated
// values, so that every rank holds the same result; spreading writes only the
// grid values a rank owns. No ghost exchange is needed.
#pragma once

#include <string>
#include <vector>

#include "grid/staggered_grid.hpp"
#include "ib/delta_kernel.hpp"

namespace rf {

// One entry of a block of J S (IBTransfer::AppendGram).
struct GramEntry {
  PetscInt row, col;
  double value;
};

// A named range of the concatenated point list (for error messages).
struct PointGroup {
  std::string name;
  PetscInt offset = 0, count = 0;
};

class IBTransfer {
 public:
  PetscErrorCode Create(const StaggeredGrid &g, const DeltaKernel &kernel);

  // Computes the weights of every point. xy: 2N interleaved coordinates.
  PetscErrorCode SetPoints(const std::vector<double> &xy, const std::vector<PointGroup> &groups);

  // U (2N, interleaved) = J (u, v). Collective (one MPI_Allreduce).
  PetscErrorCode Interpolate(Vec u, Vec v, std::vector<double> *U) const;
  // Same, for the points [offset, offset + count) only (still one Allreduce).
  PetscErrorCode InterpolateRange(Vec u, Vec v, PetscInt offset, PetscInt count, std::vector<double> *U) const;
  // (fx, fy) += scale S(F) for the points [offset, offset + count): F holds their
  // 2 count interleaved forces per unit length, ds their count Lagrangian weights.
  // (With scale = dt and (fx, fy) the velocity, this adds the impulse of the
  // force directly.) Not collective (each rank writes the grid values it owns).
  PetscErrorCode Spread(PetscInt offset, PetscInt count, const double *F, const double *ds, Vec fx, Vec fy,
                        double scale = 1.0) const;

  // Row sums r = (J S) 1 of the points [offset, offset + count) (2 count values):
  // a unit force spread with the weights ds and interpolated back. fx, fy are
  // work vectors of the grid. Collective. The preconditioner of the iterative
  // forcings (ib/direct_forcing.hpp, ib/penalty_forcing.hpp).
  PetscErrorCode RowSums(PetscInt offset, PetscInt count, const double *ds, Vec fx, Vec fy,
                         std::vector<double> *r) const;

  // The block of J S between the points of this transfer (rows) and those of
  // other (columns), without the weights ds: entry (k, l) = sum over the grid
  // of w_k w_l / (dx dy), for the velocity component c (0: u, 1: v), for
  // every pair whose supports overlap, appended with rows + row0 and columns
  // + col0. From the 1-D weights (both transfers on the same grid and kernel):
  // the same on every rank, no communication. The flaps' Gram block of the
  // constraint coupling's preconditioner (coupling/constraint.hpp).
  void AppendGram(const IBTransfer &other, int c, PetscInt row0, PetscInt col0, std::vector<GramEntry> *out) const;

  // The grid rows [*j0, *j1) that the weights of the points [offset, offset +
  // count) touch, of u (y-centres) and v (y-faces) together ([0, 0) for no
  // point): outside them a spread field is zero. The same on every rank.
  void Rows(PetscInt offset, PetscInt count, PetscInt *j0, PetscInt *j1) const;

  PetscInt Points() const { return npoints_; }
  const DeltaKernel &Kernel() const { return kernel_; }
  // Incremented by every SetPoints(): weights derived from the points (a
  // factored matrix) are current while it is unchanged.
  unsigned long Generation() const { return generation_; }

 private:
  struct Stencil1D {
    PetscInt start = 0;  // first grid index (unwrapped for x)
    int n = 0;
    static constexpr int kMax = 6;  // nodes of the widest support
    double w[kMax] = {0, 0, 0, 0, 0, 0};
  };
  void Stencil(double X, double h, double offset, Stencil1D *s) const;
  // Folds a y-stencil at the no-slip wall (see the top of this file): faces
  // false for u (y-centres), true for v (y-faces).
  void FoldAtWall(bool faces, Stencil1D *s) const;
  // The weights of the grid values this rank owns, as (position in the local
  // array of the vector, weight) pairs: point k's u-entries are
  // entries_[first_u_[k] .. first_u_[k + 1]), its v-entries likewise.
  struct Entry {
    PetscInt index;
    double w;
  };
  void AddEntries(const Stencil1D &sx, const Stencil1D &sy, std::vector<Entry> *out) const;
  // U (2 count) = the entries' weights applied to (u, v) for points
  // [offset, offset + count). Collective.
  PetscErrorCode InterpolateWith(const std::vector<Entry> &eu, const std::vector<PetscInt> &fu,
                                 const std::vector<Entry> &ev, const std::vector<PetscInt> &fv, Vec u, Vec v,
                                 PetscInt offset, PetscInt count, std::vector<double> *U) const;
  // A node index in x reduced to [0, nx) (x is periodic).
  PetscInt WrapX(PetscInt i) const { return (i % g_->nx + g_->nx) % g_->nx; }

  const StaggeredGrid *g_ = nullptr;
  DeltaKernel kernel_;
  PetscInt npoints_ = 0;
  unsigned long generation_ = 0;
  // The points of the last SetPoints() that succeeded, and how many of them
  // (leading) have their weights current.
  std::vector<double> xy_;
  PetscInt valid_ = 0;
  std::vector<Entry> entries_u_, entries_v_;
  std::vector<PetscInt> first_u_, first_v_;
  // Every point's 1-D weights: [0] u in x, [1] u in y, [2] v in x, [3] v in y.
  std::vector<Stencil1D> stencils_[4];
};

}  // namespace rf
