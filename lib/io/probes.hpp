// Velocity probes (-probes x1,y1,x2,y2,...): u and v at fixed points, by
// bilinear interpolation from their staggered locations (free-slip mirror
// values below the first and above the last row), written every step to
// probes.csv (columns t, u_1, v_1, u_2, v_2, ...). Available in every case
// with a flow. Collective: one MPI_Allreduce per sample.
#pragma once

#include <string>
#include <vector>

#include "grid/staggered_grid.hpp"
#include "io/files.hpp"
#include "io/json.hpp"

namespace rf {

class Probes {
 public:
  // Reads -probes; checks that every point lies in the domain.
  PetscErrorCode SetFromOptions(MPI_Comm comm, const StaggeredGrid &g);
  bool Empty() const { return xy_.empty(); }
  PetscInt Count() const { return (PetscInt)(xy_.size() / 2); }
  // Velocity at an arbitrary list of points (2M interleaved); any rank layout.
  static PetscErrorCode Sample(const StaggeredGrid &g, const std::vector<double> &xy, Vec u, Vec v,
                               std::vector<double> *uv);
  PetscErrorCode Open(const std::string &path);
  PetscErrorCode Reopen(const std::string &path, double bytes) { return csv_.Reopen(g_->comm, path, Columns(), bytes); }
  PetscErrorCode Bytes(double *bytes) const { return csv_.Bytes(bytes); }
  PetscErrorCode Write(double t, Vec u, Vec v);
  JsonObject ToJson() const;

 private:
  std::vector<std::string> Columns() const;  // t, u_1, v_1, u_2, ...
  const StaggeredGrid *g_ = nullptr;
  std::vector<double> xy_, uv_;
  CsvWriter csv_;
};

}  // namespace rf
