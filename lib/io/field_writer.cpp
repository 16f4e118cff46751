#include "io/field_writer.hpp"


#include "core/log_events.hpp"
#include "io/files.hpp"
#include "io/h5_serial.hpp"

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

  // Written by rank 0 alone (io/h5_serial.hpp): a failure is one error on every rank.
  SerialH5File h5(comm_, tmp);
  PetscCall(h5.Create());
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
      PetscCall(h5.WriteGrid("/u", ulab_));
    } else {
      PetscCall(h5.WriteGrid("/u", fluid->u));
    }
    PetscCall(h5.WriteGrid("/v", fluid->v));
    PetscCall(h5.WriteGrid("/p", fluid->p));
    PetscCall(h5.WriteGrid("/omega", omega_));
    PetscCall(h5.WriteGrid("/vorticity", omegac_));
    PetscCall(h5.WriteGrid("/velocity", vel3_));
    std::vector<double> xf(g.xf.begin(), g.xf.end()), xc(g.xc.begin(), g.xc.end());
    for (double &x : xf) x += frame.dx;
    for (double &x : xc) x += frame.dx;
    h5.WriteArray("/coordinates/x_face", xf, 1);
    h5.WriteArray("/coordinates/x_centre", xc, 1);
    h5.WriteArray("/coordinates/y_face", std::vector<double>(g.yf.begin(), g.yf.end()), 1);
    h5.WriteArray("/coordinates/y_centre", std::vector<double>(g.yc.begin(), g.yc.end()), 1);
  }
  for (const LagrangianSet &b : bodies) {
    const std::string grp = "/bodies/" + b.name + "/";
    h5.WriteArray(grp + "X", b.xy, 2);
    for (const auto &s : b.scalars) h5.WriteArray(grp + s.first, s.second, 1);
    for (const auto &s : b.vectors) {
      h5.WriteArray(grp + s.first, s.second, 2);
      // A 3-component copy for the XDMF readers (ParaView's vectors have 3).
      std::vector<double> v3(3 * (s.second.size() / 2), 0.0);
      for (size_t k = 0; k < s.second.size() / 2; ++k) {
        v3[3 * k] = s.second[2 * k];
        v3[3 * k + 1] = s.second[2 * k + 1];
      }
      h5.WriteArray("/xdmf/" + b.name + "/" + s.first, v3, 3);
    }
    e.bodies.push_back(BodyMeta::Of(b));
  }
  h5.Attribute("/", "time", (double)t);
  h5.Attribute("/", "step", (int)step);
  h5.Attribute("/", "index", (int)e.index);
  h5.Attribute("/", "frame_shift", (double)frame.dx);
  h5.Attribute("/", "frame_velocity", (double)frame.du);
  PetscCall(h5.Close());
  PetscCall(RenameFile(comm_, tmp, path));
  entries_.push_back(e);
  PetscCall(WriteXdmf());
  PetscCall(PetscLogEventEnd(Events().output, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// fields.xmf: one temporal collection per set (the fluid, then each body), so
// that ParaView's three readers (XDMF Reader, Xdmf3 Reader S and T) read it:
// the fluid on a 3DRectMesh of 1 x ny x nx cell centres (the Xdmf2 reader has
// no 2-D rectilinear vectors), every vector with 3 components, and names of
// their own: fluid_velocity, flap_velocity, flap_force, wall_force, ...
PetscErrorCode FieldWriter::WriteXdmf() {
  PetscFunctionBeginUser;
  std::string x;
  x += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n";
  auto item = [](const std::string &dims, const std::string &ref) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" + ref +
           "</DataItem>";
  };
  auto attribute = [](const std::string &name, bool vector, const std::string &data) {
    return "     <Attribute Name=\"" + name + "\" AttributeType=\"" + (vector ? "Vector" : "Scalar") +
           "\" Center=\"Node\">\n      " + data + "\n     </Attribute>\n";
  };
  if (g_ && !entries_.empty()) {
    const std::string dims = Format("1 %d %d", (int)g_->ny, (int)g_->nx);
    x += "  <Grid Name=\"fluid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const Entry &e : entries_) {
      x += "   <Grid Name=\"fluid\" GridType=\"Uniform\">\n";
      x += Format("    <Time Value=\"%.17g\"/>\n", (double)e.t);
      x += "    <Topology TopologyType=\"3DRectMesh\" Dimensions=\"" + dims + "\"/>\n";
      x += "    <Geometry GeometryType=\"VXVYVZ\">\n      " +
           item(std::to_string(g_->nx), e.file + ":/coordinates/x_centre") + "\n      " +
           item(std::to_string(g_->ny), e.file + ":/coordinates/y_centre") +
           "\n      <DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0</DataItem>\n"
           "    </Geometry>\n";
      x += attribute("fluid_velocity", true, item(dims + " 3", e.file + ":/velocity"));
      x += attribute("p", false, item(dims, e.file + ":/p"));
      x += attribute("vorticity", false, item(dims, e.file + ":/vorticity"));
      x += "   </Grid>\n";
    }
    x += "  </Grid>\n";
  }
  // The bodies of the first snapshot (a run's bodies do not change).
  const std::vector<BodyMeta> none;
  for (const BodyMeta &first : entries_.empty() ? none : entries_.front().bodies) {
    const std::string &name = first.name;
    const std::string kind = name.substr(0, name.find('_'));  // flap_left -> flap
    x += "  <Grid Name=\"" + name + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const Entry &e : entries_) {
      const BodyMeta *m = nullptr;
      for (const BodyMeta &b : e.bodies)
        if (b.name == name) m = &b;
      if (!m) continue;
      const int n = (int)m->points;
      const std::string grp = e.file + ":/bodies/" + name + "/", grp3 = e.file + ":/xdmf/" + name + "/";
      x += "   <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
      x += Format("    <Time Value=\"%.17g\"/>\n", (double)e.t);
      x += Format("    <Topology TopologyType=\"Polyline\" NumberOfElements=\"1\" NodesPerElement=\"%d\">\n", n);
      x += Format("     <DataItem Dimensions=\"1 %d\" NumberType=\"Int\" Format=\"XML\">", n);
      for (int k = 0; k < n; ++k) x += (k ? " " : "") + std::to_string(k);
      x += "</DataItem>\n    </Topology>\n";
      x += "    <Geometry GeometryType=\"XY\">\n      " + item(Format("%d 2", n), grp + "X") + "\n    </Geometry>\n";
      for (const std::string &s : m->scalars) x += attribute(kind + "_" + s, false, item(std::to_string(n), grp + s));
      for (const std::string &s : m->vectors) x += attribute(kind + "_" + s, true, item(Format("%d 3", n), grp3 + s));
      x += "   </Grid>\n";
    }
    x += "  </Grid>\n";
  }
  x += " </Domain>\n</Xdmf>\n";
  PetscCall(WriteTextFileAtomic(comm_, dir_ + "/fields.xmf", x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

}  // namespace rf
