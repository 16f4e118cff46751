// HDF5 snapshots of the flow and of the Lagrangian bodies, with an XDMF index
// (fields.xmf) that ParaView opens as a time series.
//
// One file per snapshot, fields_NNNNNN.h5 (N = snapshot index), holding
//   /u, /v, /p, /omega           the raw staggered arrays, shape [ny][nx]
//                                (u on x-faces, v on y-faces with v[0][:] the wall,
//                                p at centres, omega at the corners (xf_i, yf_j)),
//   /velocity                    (u, v, 0) averaged to the cell centres, [ny][nx][3],
//   /vorticity                   omega averaged to the cell centres, [ny][nx],
//   /coordinates/{x_face, x_centre, y_face, y_centre}   the 1-D grid coordinates,
//   /bodies/<name>/X             Lagrangian points, [N][2], and per-point data,
// and the attributes time, step, index, frame_shift and frame_velocity on the
// root group. Each file is written by rank 0 alone (io/h5_serial.hpp: a
// failed write is one error on every rank) to a temporary name, fsynced, and
// renamed when complete; fields.xmf is rewritten (also atomically) after every snapshot, so
// it is valid at any time.
//
// Everything is written in the lab frame. The writer is given the flow and the
// bodies in the computational frame and the frame itself (io/frame.hpp): with
// the flow in the wall's frame it writes u + du on the u-faces and in the
// centred velocity, x + dx in the x coordinates and the bodies' points, and
// adds du to the x component of the bodies' velocities (the vectors named
// "velocity" or "*_velocity"); v, p and the vorticity are frame-invariant.
// frame_shift and frame_velocity (dx, du; 0 in the lab frame) record it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "fluid/fluid_solver.hpp"
#include "io/files.hpp"
#include "io/frame.hpp"

namespace rf {

// Replicated Lagrangian data of one body, for output, in the computational
// frame (FieldWriter::Write takes it to the lab frame).
struct LagrangianSet {
  std::string name;
  std::vector<double> xy;  // 2N, interleaved x, y
  std::vector<std::pair<std::string, std::vector<double>>> scalars;  // N values each
  std::vector<std::pair<std::string, std::vector<double>>> vectors;  // 2N values each
  PetscInt Points() const { return (PetscInt)(xy.size() / 2); }
  // Whether a vector of that name is a velocity (changes with the frame).
  static bool IsVelocity(const std::string &name);
  // This body in the frame shifted by f: x += f.dx at the points, x += f.du
  // in the velocities.
  LagrangianSet Shifted(const FrameShift &f) const;
};

class FieldWriter {
 public:
  FieldWriter() = default;
  FieldWriter(const FieldWriter &) = delete;
  FieldWriter &operator=(const FieldWriter &) = delete;
  ~FieldWriter();

  // grid may be null when there is no fluid (structure-only cases).
  PetscErrorCode Create(MPI_Comm comm, const StaggeredGrid *grid, const std::string &dir);
  // One snapshot at time t; the fields and bodies in the computational frame,
  // frame the computational frame at t (written in the lab frame).
  PetscErrorCode Write(PetscInt step, PetscReal t, FluidSolver *fluid, const std::vector<LagrangianSet> &bodies,
                       const FrameShift &frame = {});
  PetscInt Snapshots() const { return (PetscInt)entries_.size(); }
  // Checkpoint: the snapshots written so far (steps and times). After a restart
  // the snapshot files beyond them are removed and fields.xmf rewritten.
  void SaveState(StateBag *bag) const;
  PetscErrorCode LoadState(MPI_Comm comm, const StateBag &bag, const std::vector<LagrangianSet> &bodies);
  std::string LastFile() const;

 private:
  struct BodyMeta {
    std::string name;
    PetscInt points = 0;
    std::vector<std::string> scalars, vectors;
    static BodyMeta Of(const LagrangianSet &b);
  };
  struct Entry {
    PetscInt index = 0, step = 0;
    PetscReal t = 0;
    std::string file;
    std::vector<BodyMeta> bodies;
  };
  PetscErrorCode WriteXdmf();

  MPI_Comm comm_ = MPI_COMM_NULL;
  const StaggeredGrid *g_ = nullptr;
  std::string dir_;
  DM da3_ = nullptr;  // dof-3 twin of the grid's DMDA, for the centred velocity
  Vec vel3_ = nullptr, uc_ = nullptr, vc_ = nullptr, omega_ = nullptr, omegac_ = nullptr, wl_ = nullptr;
  Vec ulab_ = nullptr;  // u + du (a moving frame)
  std::vector<Entry> entries_;
};

}  // namespace rf
