#include "io/field_writer.hpp"

#include <hdf5.h>
#include <petscviewerhdf5.h>

#include "core/log_events.hpp"
#include "io/files.hpp"

namespace rf {

FieldWriter::~FieldWriter() {
  Vec *vecs[] = {&vel3_, &uc_, &vc_, &omega_, &omegac_, &wl_, &ulab_};
  for (Vec *x : vecs) (void)VecDestroy(x);
  (void)DMDestroy(&da3_);
}

PetscErrorCode FieldWriter::Create(MPI_Comm comm, const StaggeredGrid *grid, const std::string &dir) {
  PetscFunctionBeginUser;
  comm_ = comm;
  g_ = grid;
  dir_ = dir;
  if (g_) {
    const PetscInt *lx, *ly;
    PetscMPIInt m, n;
    PetscInt mm, nn;
    PetscCall(DMDAGetInfo(g_->da, nullptr, nullptr, nullptr, nullptr, &mm, &nn, nullptr, nullptr, nullptr,
                          nullptr, nullptr, nullptr, nullptr));
    m = (PetscMPIInt)mm;
    n = (PetscMPIInt)nn;
    PetscCall(DMDAGetOwnershipRanges(g_->da, &lx, &ly, nullptr));
    PetscCall(DMDACreate2d(comm, DM_BOUNDARY_PERIODIC, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_BOX, g_->nx, g_->ny, m, n,
                           3, 0, lx, ly, &da3_));
    PetscCall(DMSetUp(da3_));
    PetscCall(DMCreateGlobalVector(da3_, &vel3_));
    PetscCall(PetscObjectSetName((PetscObject)vel3_, "velocity"));
    PetscCall(DMCreateGlobalVector(g_->da, &uc_));
    PetscCall(VecDuplicate(uc_, &vc_));
    PetscCall(VecDuplicate(uc_, &omega_));
    PetscCall(VecDuplicate(uc_, &omegac_));
    PetscCall(PetscObjectSetName((PetscObject)omega_, "omega"));
    PetscCall(PetscObjectSetName((PetscObject)omegac_, "vorticity"));
    PetscCall(DMCreateLocalVector(g_->da, &wl_));
    PetscCall(VecDuplicate(uc_, &ulab_));
    PetscCall(PetscObjectSetName((PetscObject)ulab_, "u"));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

bool LagrangianSet::IsVelocity(const std::string &name) {
  const std::string suffix = "_velocity";
  return name == "velocity" ||
         (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0);
}

LagrangianSet LagrangianSet::Shifted(const FrameShift &f) const {
  LagrangianSet b = *this;
  for (size_t k = 0; k < b.xy.size(); k += 2) b.xy[k] += f.dx;
  for (auto &vec : b.vectors)
    if (IsVelocity(vec.first))
      for (size_t k = 0; k < vec.second.size(); k += 2) vec.second[k] += f.du;
  return b;
}

FieldWriter::BodyMeta FieldWriter::BodyMeta::Of(const LagrangianSet &b) {
  BodyMeta m;
  m.name = b.name;
  m.points = b.Points();
  for (const auto &s : b.scalars) m.scalars.push_back(s.first);
  for (const auto &s : b.vectors) m.vectors.push_back(s.first);
  return m;
}

void FieldWriter::SaveState(StateBag *bag) const {
  std::vector<double> st;
  for (const Entry &e : entries_) {
    st.push_back((double)e.step);
    st.push_back((double)e.t);
  }
  bag->Put("fields.snapshots", st);
}

PetscErrorCode FieldWriter::LoadState(MPI_Comm comm, const StateBag &bag, const std::vector<LagrangianSet> &bodies) {
  PetscFunctionBeginUser;
  std::vector<double> st;
  PetscCall(bag.Get(comm, "fields.snapshots", &st));
  entries_.clear();
  for (size_t k = 0; k + 1 < st.size(); k += 2) {
    Entry e;
    e.index = (PetscInt)entries_.size();
    e.step = (PetscInt)st[k];
    e.t = st[k + 1];
    e.file = Format("fields_%06d.h5", (int)e.index);
    for (const LagrangianSet &b : bodies) e.bodies.push_back(BodyMeta::Of(b));
    entries_.push_back(e);
  }
  // Snapshots written after the checkpoint belong to the interrupted run: remove them.
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0)
    for (int k = (int)entries_.size();; ++k) {
      const std::string f = dir_ + "/" + Format("fields_%06d.h5", k);
      if (!FileExists(f)) break;
      std::remove(f.c_str());
    }
  PetscCall(WriteXdmf());
  PetscFunctionReturn(PETSC_SUCCESS);
}

std::string FieldWriter::LastFile() const { return entries_.empty() ? "" : entries_.back().file; }

// A vector whose entries all live on rank 0, viewed as one HDF5 dataset.
PetscErrorCode FieldWriter::WriteSerial(CollectiveIO *io, PetscViewer viewer, const char *name,
                                        const std::vector<double> &data, PetscInt bs) {
  PetscFunctionBeginUser;
  if (io->Failed()) PetscFunctionReturn(PETSC_SUCCESS);
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  const PetscInt n = (PetscInt)data.size();
  Vec x;
  PetscCall(VecCreate(comm_, &x));
  PetscCall(VecSetSizes(x, rank == 0 ? n : 0, n));
  PetscCall(VecSetBlockSize(x, bs));
  PetscCall(VecSetType(x, VECMPI));
  PetscCall(PetscObjectSetName((PetscObject)x, name));
  if (rank == 0) {
    PetscScalar *a;
    PetscCall(VecGetArray(x, &a));
    for (PetscInt k = 0; k < n; ++k) a[k] = data[k];
    PetscCall(VecRestoreArray(x, &a));
  }
  PetscCall(io->Step([&] { return VecView(x, viewer); }));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Closes an HDF5 viewer on every rank: a step of io when the writes went well
// (closing flushes data, so it can fail on a full disk), otherwise a close
// whose outcome does not matter.
PetscErrorCode CloseViewer(CollectiveIO *io, PetscViewer *viewer) {
  PetscFunctionBeginUser;
  if (!*viewer) PetscFunctionReturn(PETSC_SUCCESS);
  if (!io->Failed()) PetscCall(io->Step([&] { return PetscViewerDestroy(viewer); }));
  else PetscCall(io->Always([&] { return PetscViewerDestroy(viewer); }));
  // PETSc 3.18's HDF5 VecView leaves HDF5 identifiers open (about 3.8 kB per
  // vector, 19 kB per checkpoint, held until HDF5 closes): closing the library
  // frees them (it starts again at the next call; the quiet error mode with it).
  H5close();
  QuietHdf5();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldWriter::Write(PetscInt step, PetscReal t, FluidSolver *fluid,
                                  const std::vector<LagrangianSet> &bodies_computational, const FrameShift &frame) {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(Events().output, 0, 0, 0, 0));
  Entry e;
  e.index = (PetscInt)entries_.size();
  e.step = step;
  e.t = t;
  e.file = Format("fields_%06d.h5", (int)e.index);
  const std::string path = dir_ + "/" + e.file, tmp = path + ".tmp";

  const bool moving = frame.dx != 0 || frame.du != 0;
  std::vector<LagrangianSet> shifted;
  if (moving)
    for (const LagrangianSet &b : bodies_computational) shifted.push_back(b.Shifted(frame));
  const std::vector<LagrangianSet> &bodies = moving ? shifted : bodies_computational;

  // Every HDF5 call is a step of io: a failure on any rank is seen by every
  // rank before the next collective call (no rank waits for one that failed).
  {
    // The data, and HDF5's metadata, with a margin: no write starts that cannot end.
    double values = 0;
    if (fluid && g_) values += 8.0 * (double)g_->nx * (double)g_->ny + 2.0 * (g_->nx + g_->ny + 2);
    for (const LagrangianSet &b : bodies) {
      values += (double)b.xy.size();
      for (const auto &x : b.scalars) values += (double)x.second.size();
      for (const auto &x : b.vectors) values += (double)x.second.size();
    }
    PetscCall(EnsureSpace(comm_, tmp, 1.1 * 8.0 * values + 128e3));
  }
  CollectiveIO io(comm_, tmp);
  PetscViewer viewer = nullptr;
  PetscCall(io.Step([&] { return PetscViewerHDF5Open(comm_, tmp.c_str(), FILE_MODE_WRITE, &viewer); }));
  auto view = [&](Vec x) { return io.Step([&] { return VecView(x, viewer); }); };
  if (fluid && g_) {
    const StaggeredGrid &g = *g_;
    PetscCall(FillVelocityGhosts(g, fluid->u, fluid->v, fluid->ul, fluid->vl));
    PetscCall(Vorticity(g, fluid->ul, fluid->vl, omega_));
    PetscCall(CellCentredVelocity(g, fluid->ul, fluid->vl, uc_, vc_));
    // corner vorticity -> cell centres (the top row of corners, y = ly, has omega = 0)
    PetscCall(DMGlobalToLocalBegin(g.da, omega_, INSERT_VALUES, wl_));
    PetscCall(DMGlobalToLocalEnd(g.da, omega_, INSERT_VALUES, wl_));
    {
      const PetscScalar **w, **a, **b;
      PetscScalar **wc, ***vel;
      PetscCall(DMDAVecGetArrayRead(g.da, wl_, &w));
      PetscCall(DMDAVecGetArrayRead(g.da, uc_, &a));
      PetscCall(DMDAVecGetArrayRead(g.da, vc_, &b));
      PetscCall(DMDAVecGetArray(g.da, omegac_, &wc));
      PetscCall(DMDAVecGetArrayDOF(da3_, vel3_, &vel));
      for (PetscInt j = g.ys; j < g.ys + g.ym; ++j)
        for (PetscInt i = g.xs; i < g.xs + g.xm; ++i) {
          const PetscReal top = (j + 1 < g.ny) ? w[j + 1][i] + w[j + 1][i + 1] : 0.0;
          wc[j][i] = 0.25 * (w[j][i] + w[j][i + 1] + top);
          vel[j][i][0] = a[j][i] + frame.du;
          vel[j][i][1] = b[j][i];
          vel[j][i][2] = 0.0;
        }
      PetscCall(DMDAVecRestoreArrayRead(g.da, wl_, &w));
      PetscCall(DMDAVecRestoreArrayRead(g.da, uc_, &a));
      PetscCall(DMDAVecRestoreArrayRead(g.da, vc_, &b));
      PetscCall(DMDAVecRestoreArray(g.da, omegac_, &wc));
      PetscCall(DMDAVecRestoreArrayDOF(da3_, vel3_, &vel));
    }
    if (frame.du != 0) {
      PetscCall(VecCopy(fluid->u, ulab_));
      PetscCall(VecShift(ulab_, frame.du));
      PetscCall(view(ulab_));
    } else {
      PetscCall(view(fluid->u));
    }
    PetscCall(view(fluid->v));
    PetscCall(view(fluid->p));
    PetscCall(view(omega_));
    PetscCall(view(omegac_));
    PetscCall(view(vel3_));
    if (!io.Failed()) PetscCall(PetscViewerHDF5PushGroup(viewer, "/coordinates"));
    std::vector<double> xf(g.xf.begin(), g.xf.end()), xc(g.xc.begin(), g.xc.end());
    for (double &x : xf) x += frame.dx;
    for (double &x : xc) x += frame.dx;
    PetscCall(WriteSerial(&io, viewer, "x_face", xf, 1));
    PetscCall(WriteSerial(&io, viewer, "x_centre", xc, 1));
    PetscCall(WriteSerial(&io, viewer, "y_face", g.yf, 1));
    PetscCall(WriteSerial(&io, viewer, "y_centre", g.yc, 1));
    if (!io.Failed()) PetscCall(PetscViewerHDF5PopGroup(viewer));
  }
  for (const LagrangianSet &b : bodies) {
    if (!io.Failed()) PetscCall(PetscViewerHDF5PushGroup(viewer, ("/bodies/" + b.name).c_str()));
    PetscCall(WriteSerial(&io, viewer, "X", b.xy, 2));
    for (const auto &s : b.scalars) PetscCall(WriteSerial(&io, viewer, s.first.c_str(), s.second, 1));
    for (const auto &s : b.vectors) PetscCall(WriteSerial(&io, viewer, s.first.c_str(), s.second, 2));
    if (!io.Failed()) PetscCall(PetscViewerHDF5PopGroup(viewer));
    e.bodies.push_back(BodyMeta::Of(b));
  }
  const PetscReal shift = frame.dx, speed = frame.du;
  PetscCall(io.Step([&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "time", PETSC_REAL, &t));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "step", PETSC_INT, &step));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "index", PETSC_INT, &e.index));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "frame_shift", PETSC_REAL, &shift));
    PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "frame_velocity", PETSC_REAL, &speed));
    PetscFunctionReturn(PETSC_SUCCESS);
  }));
  PetscCall(CloseViewer(&io, &viewer));
  if (io.Failed()) {
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(comm_, &rank));
    if (rank == 0) std::remove(tmp.c_str());
  }
  PetscCall(io.Finish());
  PetscCall(SyncFile(comm_, tmp));
  PetscCall(RenameFile(comm_, tmp, path));
  entries_.push_back(e);
  PetscCall(WriteXdmf());
  PetscCall(PetscLogEventEnd(Events().output, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FieldWriter::WriteXdmf() {
  PetscFunctionBeginUser;
  std::string x;
  x += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n";
  x += "  <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  auto item = [](const std::string &dims, const std::string &ref) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + ref +
           "</DataItem>";
  };
  for (const Entry &e : entries_) {
    x += "   <Grid Name=\"snapshot_" + std::to_string(e.index) + "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    x += Format("    <Time Value=\"%.12g\"/>\n", (double)e.t);
    if (g_) {
      const std::string dims = Format("%d %d", (int)g_->ny, (int)g_->nx);
      x += "    <Grid Name=\"fluid\" GridType=\"Uniform\">\n";
      x += "     <Topology TopologyType=\"2DRectMesh\" Dimensions=\"" + dims + "\"/>\n";
      x += "     <Geometry GeometryType=\"VXVY\">\n      " +
           item(std::to_string(g_->nx), e.file + ":/coordinates/x_centre") + "\n      " +
           item(std::to_string(g_->ny), e.file + ":/coordinates/y_centre") + "\n     </Geometry>\n";
      x += "     <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n      " +
           item(dims + " 3", e.file + ":/velocity") + "\n     </Attribute>\n";
      x += "     <Attribute Name=\"p\" AttributeType=\"Scalar\" Center=\"Node\">\n      " + item(dims, e.file + ":/p") +
           "\n     </Attribute>\n";
      x += "     <Attribute Name=\"vorticity\" AttributeType=\"Scalar\" Center=\"Node\">\n      " +
           item(dims, e.file + ":/vorticity") + "\n     </Attribute>\n";
      x += "    </Grid>\n";
    }
    for (const BodyMeta &m : e.bodies) {
      const std::string &name = m.name;
      const int n = (int)m.points;
      const std::string grp = e.file + ":/bodies/" + name + "/";
      x += "    <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
      x += Format("     <Topology TopologyType=\"Polyline\" NumberOfElements=\"1\" NodesPerElement=\"%d\">\n", n);
      x += Format("      <DataItem Dimensions=\"1 %d\" NumberType=\"Int\" Format=\"XML\">", n);
      for (int k = 0; k < n; ++k) x += (k ? " " : "") + std::to_string(k);
      x += "</DataItem>\n     </Topology>\n";
      x += "     <Geometry GeometryType=\"XY\">\n      " + item(Format("%d 2", n), grp + "X") + "\n     </Geometry>\n";
      for (const std::string &s : m.scalars)
        x += "     <Attribute Name=\"" + s + "\" AttributeType=\"Scalar\" Center=\"Node\">\n      " +
             item(std::to_string(n), grp + s) + "\n     </Attribute>\n";
      for (const std::string &s : m.vectors)
        x += "     <Attribute Name=\"" + s + "\" AttributeType=\"Vector\" Center=\"Node\">\n      " +
             item(Format("%d 2", n), grp + s) + "\n     </Attribute>\n";
      x += "    </Grid>\n";
    }
    x += "   </Grid>\n";
  }
  x += "  </Grid>\n </Domain>\n</Xdmf>\n";
  PetscCall(WriteTextFileAtomic(comm_, dir_ + "/fields.xmf", x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
