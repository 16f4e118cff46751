// Discrete operators of the MAC scheme on the stretched grid (grid/staggered_grid.hpp).
//
// Second-order central differences in conservative (divergence) form:
//   N(u)   = d(uu)/dx + d(uv)/dy at u-faces,   N(v) = d(uv)/dx + d(vv)/dy at v-faces,
//   L(u)   = the 5-point Laplacian with the local spacings,
//   D(u,v) = (u_{i+1} - u_i)/dx + (v_{j+1} - v_j)/dy_j   at cell centres,
//   G(p)   = ((p_i - p_{i-1})/dx, (p_j - p_{j-1})/(yc_j - yc_{j-1}))  at the faces,
// so that -V D G (V the cell areas) is the symmetric matrix of the pressure
// Poisson problem. Values of u on the corner points, needed by the uv fluxes,
// are linear interpolations in y (second order on the stretched grid).
//
// Boundary conditions, imposed through the ghost rows of the local vectors:
// periodic in x (DMDA); free slip at y = ly: v = 0 and du/dy = 0, i.e.
// u_{ny} = u_{ny-1}, v_{ny} = 0; at y = 0 v = 0 (v_0 = 0, v_{-1} = -v_1) and
//   free slip (default):           du/dy = 0,  u_{-1} = u_0;
//   no slip (g.no_slip_bottom):    u = 0, the wall at rest, u_{-1} = -u_0
//                                  (odd about the wall face; the mirror row
//                                  lies hyc[0] = dy below the first centre).
// The viscous flux through y = 0 is (u_0 - u_{-1}) / hyc[0] (zero under free
// slip, 2 u_0 / dy under no slip); the advective flux through it is zero
// (v = 0). Under no slip the first row's Laplacian has an O(1) truncation
// error for a general profile (exact for one odd about the wall), the
// velocity's error is still second order.
#pragma once

#include "grid/staggered_grid.hpp"

namespace rf {

// Global (u, v) -> local vectors with every ghost value set (periodic scatter,
// then the rows of the walls). ul and vl are local vectors of g.da.
PetscErrorCode FillVelocityGhosts(const StaggeredGrid &g, Vec u, Vec v, Vec ul, Vec vl);

// ru = -N(u) + L(u) / Re at u-faces, rv likewise at v-faces (rv = 0 on the wall row j = 0).
// ul, vl are ghosted local vectors; ru, rv global vectors.
PetscErrorCode MomentumRHS(const StaggeredGrid &g, Vec ul, Vec vl, PetscReal inv_re, Vec ru, Vec rv);

// div = D(u, v) at cell centres (ghosted ul, vl; div global).
PetscErrorCode Divergence(const StaggeredGrid &g, Vec ul, Vec vl, Vec div);

// One row j of D(u, v) times s, into d[i0, i1): u the row's u-faces, u_end
// the one past u[i1 - 1] (the ghost, or with whole rows the periodic u[0]),
// v and vn the v-faces of rows j and j + 1, idx = 1 / dx, ihy = 1 / hy_j.
// Divergence(), ProjectionSource() and FluidSolver::ProjectField's banded right side.
inline void DivergenceRow(const PetscScalar *__restrict u, PetscScalar u_end, const PetscScalar *__restrict v,
                          const PetscScalar *__restrict vn, PetscReal idx, PetscReal ihy, PetscReal s, PetscInt i0,
                          PetscInt i1, PetscScalar *__restrict d) {
  for (PetscInt i = i0; i + 1 < i1; ++i) d[i] = ((u[i + 1] - u[i]) * idx + (vn[i] - v[i]) * ihy) * s;
  if (i1 > i0) d[i1 - 1] = ((u_end - u[i1 - 1]) * idx + (vn[i1 - 1] - v[i1 - 1]) * ihy) * s;
}

// The projection's right side, rhs = -V D(u, v) / dt (V_j = dx hy_j the
// cell's area; ghosted ul, vl; rhs global): Divergence() with each row times
// ProjectionRowScale(g, j, dt).
PetscErrorCode ProjectionSource(const StaggeredGrid &g, Vec ul, Vec vl, PetscReal dt, Vec rhs);
inline PetscReal ProjectionRowScale(const StaggeredGrid &g, PetscInt j, PetscReal dt) { return -g.dx * g.hy[j] / dt; }

// u -= scale * G_x(p), v -= scale * G_y(p) (pl ghosted; v untouched on j = 0).
PetscErrorCode SubtractGradient(const StaggeredGrid &g, Vec pl, PetscReal scale, Vec u, Vec v);

// Vorticity dv/dx - du/dy at the cell corners (xf_i, yf_j), j = 0 .. ny-1 (on y = 0:
// zero under free slip, -2 u_0 / dy under no slip). ul, vl ghosted; omega global.
PetscErrorCode Vorticity(const StaggeredGrid &g, Vec ul, Vec vl, Vec omega);

// Face values averaged to the cell centres (ghosted ul, vl; uc, vc global).
PetscErrorCode CellCentredVelocity(const StaggeredGrid &g, Vec ul, Vec vl, Vec uc, Vec vc);

// Global reductions of the velocity field.
struct FlowNorms {
  PetscReal kinetic_energy = 0;  // 1/2 sum (u^2 + v^2) dA over the faces' control areas
  PetscReal momentum_x = 0;      // sum u dA over the u-faces' control areas
  PetscReal area = 0;            // sum dA over the u-faces (the domain's area)
  PetscReal max_u = 0, max_v = 0;
  PetscReal cfl_rate = 0;        // max over faces of |u|/dx + |v|/dy (times dt gives the CFL number)
};
PetscErrorCode ComputeFlowNorms(const StaggeredGrid &g, Vec u, Vec v, FlowNorms *n);

}  // namespace rf
