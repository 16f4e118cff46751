// The staggered (MAC) grid of the flow solver.
//
// Domain [0, lx] x [0, ly], periodic in x, a free-slip wall at y = ly and at
// y = 0 a free-slip wall or, with no_slip_bottom, a no-slip wall at rest (the
// eye wall in its own frame; fluid/operators.hpp imposes both).
// Cells are uniform in x (dx = lx / nx). In y they are uniform (dy) up to the
// height y_uniform and grow geometrically above it,
//     dy_k = dy q^k,  k = 1 .. n_s,   dy sum_k q^k = ly - y_uniform,
// where n_s is the nearest integer to the count the nominal ratio gives and q
// is then adjusted (minimally) so that the top face lands exactly on ly.
// This is the paper's grid (Kheirandish et al. 2022, section 2.4): dx = 1/60,
// dy = 1/40 on [0, 1.5], ratio 1.1 above.
//
// Refinement by a factor r multiplies every cell count by r (nx, the uniform
// band's count, and the stretched count n_s of the unrefined grid) and lands
// the r n_s stretched cells on ly with the ratio that does so, close to q^(1/r).
// The refined grids thus sample one smooth mapping y(eta); a ratio kept fixed
// under refinement would not, and would spoil the observed order.
//
// Unknowns, all on one DMDA of nx x ny points with identical ownership:
//   p(i, j) at the cell centre (xc_i, yc_j),
//   u(i, j) on the x-face      (xf_i, yc_j),   xf_i = i dx,
//   v(i, j) on the y-face      (xc_i, yf_j);   v(i, 0) = 0 is the bottom wall,
//                                              the top face yf_ny carries v = 0
//                                              and is not stored.
#pragma once

#include <petscdmda.h>

#include <vector>

#include "core/petsc_util.hpp"

namespace rf {

// What the options describe; a case sets the defaults before the options are read.
struct GridSpec {
  PetscReal lx = 6.0;
  PetscReal ly = 2.5;
  PetscInt nx = 360;
  PetscReal y_uniform = 1.5;
  PetscInt ny_uniform = 60;
  PetscReal stretch_ratio = 1.1;
  PetscReal refine = 1.0;
  // The bottom y = 0: free slip (false), or a no-slip wall at rest (true: the
  // eye wall in its own frame, -wall_treatment boundary). Set by the case, not
  // an option.
  bool no_slip_bottom = false;

  // Reads -grid_lx, -grid_ly, -grid_nx, -grid_y_uniform, -grid_ny_uniform,
  // -grid_stretch_ratio and -grid_refine, and checks them.
  PetscErrorCode SetFromOptions(MPI_Comm comm);
  // Checks the values (also after SetFromOptions, for specs built in code).
  PetscErrorCode Validate(MPI_Comm comm) const;
};

class StaggeredGrid {
 public:
  StaggeredGrid() = default;
  StaggeredGrid(const StaggeredGrid &) = delete;
  StaggeredGrid &operator=(const StaggeredGrid &) = delete;
  ~StaggeredGrid();

  // Builds the coordinates and the DMDA. Collective.
  PetscErrorCode Create(MPI_Comm comm, const GridSpec &spec);

  MPI_Comm comm = MPI_COMM_NULL;
  DM da = nullptr;  // dof 1, periodic x, ghosted y, box stencil of width 1

  PetscInt nx = 0, ny = 0;       // cells
  PetscInt ny_uniform = 0;       // cells in the uniform band
  PetscInt ny_stretched = 0;     // cells above it
  PetscReal lx = 0, ly = 0;
  PetscReal dx = 0;              // uniform x spacing
  PetscReal dy = 0;              // y spacing in the uniform band
  PetscReal y_uniform = 0;       // top of the uniform band
  PetscReal stretch_used = 1.0;  // ratio after landing the top face on ly
  PetscReal refine = 1.0;
  bool no_slip_bottom = false;   // GridSpec::no_slip_bottom

  std::vector<PetscReal> xf;   // x faces, nx + 1
  std::vector<PetscReal> xc;   // x centres, nx
  std::vector<PetscReal> yf;   // y faces, ny + 1 (yf[0] = 0, yf[ny] = ly)
  std::vector<PetscReal> yc;   // y centres, ny
  std::vector<PetscReal> hy;   // cell heights yf[j+1] - yf[j], ny
  std::vector<PetscReal> hyc;  // yc[j] - yc[j-1] for j >= 1 (hyc[0] = 2 yc[0], to the mirror)

  // Owned block of the DMDA: i in [xs, xs + xm), j in [ys, ys + ym).
  PetscInt xs = 0, ys = 0, xm = 0, ym = 0;

  PetscReal CellArea(PetscInt j) const { return dx * hy[j]; }
  PetscReal MinDy() const;
  PetscReal MaxDy() const;
};

// Geometric stretching: number of cells n and the ratio q such that
// h * sum_{k=1..n} q^k = length, starting from the nominal ratio q0 >= 1.
PetscErrorCode StretchedLayer(PetscReal h, PetscReal length, PetscReal q0, PetscInt *n,
                              PetscReal *q);
// The ratio q with h * sum_{k=1..n} q^k = length for a given count n.
PetscErrorCode StretchedLayerWithCount(PetscReal h, PetscReal length, PetscInt n, PetscReal *q);

}  // namespace rf
