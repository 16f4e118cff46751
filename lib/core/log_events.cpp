#include "core/log_events.hpp"

namespace rf {

const LogEvents &Events() {
  static LogEvents ev;
  static bool registered = false;
  if (!registered) {
    PetscClassId cls;
    (void)PetscClassIdRegister("retinaflaps", &cls);
    (void)PetscLogEventRegister("RF_Interpolate", cls, &ev.interpolate);
    (void)PetscLogEventRegister("RF_FlapSolve", cls, &ev.flap_solve);
    (void)PetscLogEventRegister("RF_Spread", cls, &ev.spread);
    (void)PetscLogEventRegister("RF_WallForcing", cls, &ev.wall_forcing);
    (void)PetscLogEventRegister("RF_FlapForcing", cls, &ev.flap_forcing);
    (void)PetscLogEventRegister("RF_Constraint", cls, &ev.constraint);
    (void)PetscLogEventRegister("RF_ConstraintField", cls, &ev.constraint_fields);
    (void)PetscLogEventRegister("RF_Momentum", cls, &ev.momentum);
    (void)PetscLogEventRegister("RF_Poisson", cls, &ev.poisson);
    (void)PetscLogEventRegister("RF_Projection", cls, &ev.projection);
    (void)PetscLogEventRegister("RF_Diagnostics", cls, &ev.diagnostics);
    (void)PetscLogEventRegister("RF_Output", cls, &ev.output);
    (void)PetscLogEventRegister("RF_StepStart", cls, &ev.step_start);
    (void)PetscLogStageRegister("Timed steps", &ev.timed);
    registered = true;
  }
  return ev;
}

std::vector<Phase> TopLevelPhases() {
  const LogEvents &e = Events();
  return {{"flap_solve", e.flap_solve},     {"momentum", e.momentum},     {"flap_forcing", e.flap_forcing}, {"constraint", e.constraint},
          {"constraint_fields", e.constraint_fields},
          {"wall_forcing", e.wall_forcing}, {"poisson", e.poisson},       {"projection", e.projection},
          {"diagnostics", e.diagnostics},   {"output", e.output},         {"step_start", e.step_start}};
}

}  // namespace rf
