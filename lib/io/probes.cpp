#include "io/probes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace rf {
namespace {

// Bracketing index j and weight w along sorted nodes c (value = (1-w) c[j] + w c[j+1]);
// outside [c.front(), c.back()] the end value is used (w clipped).
void Bracket(const std::vector<double> &c, double y, PetscInt *j, double *w) {
  if (y <= c.front()) {
    *j = 0;
    *w = 0;
    return;
  }
  if (y >= c.back()) {
    *j = (PetscInt)c.size() - 2;
    *w = 1;
    return;
  }
  const PetscInt k = (PetscInt)(std::upper_bound(c.begin(), c.end(), y) - c.begin()) - 1;
  *j = k;
  *w = (y - c[k]) / (c[k + 1] - c[k]);
}

}  // namespace

PetscErrorCode Probes::SetFromOptions(MPI_Comm comm, const StaggeredGrid &g) {
  PetscFunctionBeginUser;
  g_ = &g;
  // As many numbers as the value holds (the option's text, counted first).
  PetscInt n = 0;
  {
    std::vector<char> text(1 << 20, 0);
    PetscBool given = PETSC_FALSE;
    PetscCall(PetscOptionsGetString(nullptr, nullptr, "-probes", text.data(), text.size(), &given));
    if (given && text[0]) n = 1 + (PetscInt)std::count(text.begin(), text.begin() + std::strlen(text.data()), ',');
  }
  PetscCheck(n <= 2 * kMaxProbes, comm, kErrInput, "-probes: %" PetscInt_FMT " numbers; at most %d points (%d numbers) "
             "are allowed", n, (int)kMaxProbes, (int)(2 * kMaxProbes));
  std::vector<PetscReal> vals(std::max<PetscInt>(n, 1));
  PetscBool set = PETSC_FALSE;
  PetscOptionsBegin(comm, nullptr, "Velocity probes", nullptr);
  PetscCall(PetscOptionsRealArray("-probes", "Probe points x1,y1,x2,y2,... (velocity written to probes.csv)", "docs/OPTIONS.md",
                                  vals.data(), &n, &set));
  PetscOptionsEnd();
  xy_.clear();
  if (!set) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCheck(n > 0 && n % 2 == 0, comm, kErrInput, "-probes needs pairs x,y (got %" PetscInt_FMT " numbers)", n);
  for (PetscInt k = 0; k < n; k += 2) {
    const double x = vals[k], y = vals[k + 1];
    PetscCheck(std::isfinite(x) && std::isfinite(y), comm, kErrInput, "-probes: point %d (%g, %g) is not finite",
               (int)(k / 2 + 1), x, y);
    PetscCheck(x >= 0 && x <= g.lx && y >= 0 && y <= g.ly, comm, kErrInput,
               "-probes: point %d (%g, %g) lies outside the domain [0, %g] x [0, %g]", (int)(k / 2 + 1), x, y,
               (double)g.lx, (double)g.ly);
    xy_.push_back(x);
    xy_.push_back(y);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Probes::Sample(const StaggeredGrid &g, const std::vector<double> &xy, Vec u, Vec v,
                              std::vector<double> *uv, const FrameShift &frame) {
  PetscFunctionBeginUser;
  const PetscInt m = (PetscInt)(xy.size() / 2);
  std::vector<double> part(2 * m, 0.0);
  std::vector<double> yfv(g.yf.begin(), g.yf.end());  // v nodes: faces 0 .. ny (v = 0 at both ends)
  const PetscScalar **a, **b;
  PetscCall(DMDAVecGetArrayRead(g.da, u, &a));
  PetscCall(DMDAVecGetArrayRead(g.da, v, &b));
  auto owned = [&](PetscInt i, PetscInt j) { return i >= g.xs && i < g.xs + g.xm && j >= g.ys && j < g.ys + g.ym; };
  for (PetscInt k = 0; k < m; ++k) {
    const double x = xy[2 * k] - frame.dx, y = xy[2 * k + 1];  // in the computational frame
    // u at (i dx, yc_j)
    {
      const double s = x / g.dx;
      const PetscInt i0 = (PetscInt)std::floor(s);
      const double wx = s - i0;
      if (g.no_slip_bottom && y < g.yc[0]) {
        // between the wall (u' = 0) and the first row
        const double wy = y / g.yc[0];
        for (int di = 0; di < 2; ++di) {
          const PetscInt i = ((i0 + di) % g.nx + g.nx) % g.nx;
          if (owned(i, 0)) part[2 * k] += (di ? wx : 1 - wx) * wy * PetscRealPart(a[0][i]);
        }
      } else {
        PetscInt j0;
        double wy;
        Bracket(g.yc, y, &j0, &wy);
        for (int di = 0; di < 2; ++di)
          for (int dj = 0; dj < 2; ++dj) {
            const PetscInt i = ((i0 + di) % g.nx + g.nx) % g.nx, j = j0 + dj;
            if (owned(i, j)) part[2 * k] += (di ? wx : 1 - wx) * (dj ? wy : 1 - wy) * PetscRealPart(a[j][i]);
          }
      }
    }
    // v at (xc_i, yf_j); the top face (j = ny) carries v = 0 and is not stored
    {
      const double s = x / g.dx - 0.5;
      const PetscInt i0 = (PetscInt)std::floor(s);
      const double wx = s - i0;
      PetscInt j0;
      double wy;
      Bracket(yfv, y, &j0, &wy);
      for (int di = 0; di < 2; ++di)
        for (int dj = 0; dj < 2; ++dj) {
          const PetscInt i = ((i0 + di) % g.nx + g.nx) % g.nx, j = j0 + dj;
          if (j < g.ny && owned(i, j)) part[2 * k + 1] += (di ? wx : 1 - wx) * (dj ? wy : 1 - wy) * PetscRealPart(b[j][i]);
        }
    }
  }
  PetscCall(DMDAVecRestoreArrayRead(g.da, u, &a));
  PetscCall(DMDAVecRestoreArrayRead(g.da, v, &b));
  uv->assign(2 * m, 0.0);
  PetscCallMPI(MPI_Allreduce(part.data(), uv->data(), (int)(2 * m), MPI_DOUBLE, MPI_SUM, g.comm));
  if (frame.du != 0)
    for (PetscInt k = 0; k < m; ++k) (*uv)[2 * k] += frame.du;
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::vector<std::string> Probes::Columns() const {
  std::vector<std::string> cols = {"t"};
  for (PetscInt k = 1; k <= Count(); ++k) {
    cols.push_back(Format("u_%d", (int)k));
    cols.push_back(Format("v_%d", (int)k));
  }
  return cols;
}

PetscErrorCode Probes::Open(const std::string &path) {
  PetscFunctionBeginUser;
  PetscCall(csv_.Open(g_->comm, path, Columns()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Probes::Write(double t, Vec u, Vec v, const FrameShift &frame) {
  PetscFunctionBeginUser;
  PetscCall(Sample(*g_, xy_, u, v, &uv_, frame));
  std::vector<double> row = {t};
  row.insert(row.end(), uv_.begin(), uv_.end());
  PetscCall(csv_.Row(row));
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject Probes::ToJson() const {
  JsonObject o;
  o.Add("count", (long long)Count()).Add("points", xy_);
  return o;
}

}  // namespace rf
