// Velocity probes (-probes x1,y1,x2,y2,...): u and v at points fixed in the
// lab frame, by bilinear interpolation from their staggered locations, written
// every step to probes.csv (columns t, u_1, v_1, u_2, v_2, ...). Above the last
// row of u the free-slip mirror value is used; below the first, the mirror
// value under free slip and, with a no-slip bottom, the linear interpolation
// to the wall's u' = 0. When the flow is solved in a moving frame (io/frame.hpp)
// a probe samples the computational field at x - dx and adds du to u, so
// probes.csv is in the lab frame. Available in every case with a flow.
// Collective: one MPI_Allreduce per sample.
#pragma once

#include <string>
#include <vector>

#include "grid/staggered_grid.hpp"
#include "io/frame.hpp"
#include "io/files.hpp"
#include "io/json.hpp"

namespace rf {

class Probes {
 public:
  static constexpr int kMaxProbes = 10000;  // points; more are an input error
  // Reads -probes; checks that every point is finite and lies in the domain
  // ([0, lx] x [0, ly]); at most kMaxProbes points.
  PetscErrorCode SetFromOptions(MPI_Comm comm, const StaggeredGrid &g);
  bool Empty() const { return xy_.empty(); }
  PetscInt Count() const { return (PetscInt)(xy_.size() / 2); }
  // Velocity at an arbitrary list of lab-frame points (2M interleaved), in the
  // lab frame, from the computational fields (u, v) and the frame; any rank layout.
  static PetscErrorCode Sample(const StaggeredGrid &g, const std::vector<double> &xy, Vec u, Vec v,
                               std::vector<double> *uv, const FrameShift &frame = {});
  PetscErrorCode Open(const std::string &path);
  PetscErrorCode Reopen(const std::string &path, double bytes) { return csv_.Reopen(g_->comm, path, Columns(), bytes); }
  PetscErrorCode Bytes(double *bytes) const { return csv_.Bytes(bytes); }
  // One row at time t; frame: the computational frame at t.
  PetscErrorCode Write(double t, Vec u, Vec v, const FrameShift &frame = {});
  JsonObject ToJson() const;

 private:
  std::vector<std::string> Columns() const;  // t, u_1, v_1, u_2, ...
  const StaggeredGrid *g_ = nullptr;
  std::vector<double> xy_, uv_;
  CsvWriter csv_;
};

}  // namespace rf
