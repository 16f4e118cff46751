#include "physics/parameters.hpp"

#include <cmath>

namespace rf {
namespace {
constexpr PetscReal kPi = 3.14159265358979323846;
}

PetscErrorCode PhysicalParameters::SetFromOptions(MPI_Comm comm, bool read_gamma) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, nullptr, "Physical parameters (SI units, Table 1 of the paper)", nullptr);
  PetscCall(PetscOptionsReal("-alpha_deg", "Saccade amplitude alpha (degrees)", "docs/OPTIONS.md", alpha_deg, &alpha_deg, nullptr));
  PetscCall(PetscOptionsReal("-saccade_duration", "Saccade duration d in s (0: main-sequence law d0 + d1 alpha)",
                             "docs/OPTIONS.md", saccade_duration, &saccade_duration, nullptr));
  PetscCall(PetscOptionsReal("-saccade_law_intercept", "Main-sequence law: d0 in s", "docs/OPTIONS.md", law_intercept,
                             &law_intercept, nullptr));
  PetscCall(PetscOptionsReal("-saccade_law_slope", "Main-sequence law: d1 in s per degree", "docs/OPTIONS.md", law_slope,
                             &law_slope, nullptr));
  PetscCall(PetscOptionsReal("-eye_radius", "Eye radius R in m", "docs/OPTIONS.md", eye_radius, &eye_radius, nullptr));
  PetscCall(PetscOptionsReal("-fluid_density", "Vitreous density rho_f in kg/m^3", "docs/OPTIONS.md", fluid_density,
                             &fluid_density, nullptr));
  PetscCall(PetscOptionsReal("-fluid_viscosity", "Vitreous viscosity mu in Pa s", "docs/OPTIONS.md", fluid_viscosity,
                             &fluid_viscosity, nullptr));
  PetscCall(PetscOptionsReal("-flap_length", "Flap length L in m (the length scale)", "docs/OPTIONS.md", flap_length,
                             &flap_length, nullptr));
  PetscCall(PetscOptionsReal("-flap_thickness", "Flap thickness a in m", "docs/OPTIONS.md", flap_thickness, &flap_thickness,
                             nullptr));
  PetscCall(PetscOptionsReal("-flap_density", "Flap density rho_s in kg/m^3", "docs/OPTIONS.md", flap_density, &flap_density,
                             nullptr));
  PetscCall(PetscOptionsReal("-flap_youngs_modulus", "Flap Young's modulus E in Pa", "docs/OPTIONS.md", flap_youngs_modulus,
                             &flap_youngs_modulus, nullptr));
  PetscCall(PetscOptionsReal("-reynolds", "Reynolds number (0: derived from the physical parameters)", "docs/OPTIONS.md",
                             reynolds_override, &reynolds_override, nullptr));
  if (read_gamma)
    PetscCall(PetscOptionsReal("-flap_gamma", "Bending stiffness gamma in the paper's scaling (0: derived)", "docs/OPTIONS.md",
                               gamma_override, &gamma_override, nullptr));
  PetscOptionsEnd();
  PetscCall(Derive(comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PhysicalParameters::Derive(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscCheck(alpha_deg > 0, comm, kErrInput, "-alpha_deg must be positive (got %g)", (double)alpha_deg);
  PetscCheck(alpha_deg < 90, comm, kErrInput, "-alpha_deg must be below 90 degrees (got %g)", (double)alpha_deg);
  PetscCheck(saccade_duration >= 0, comm, kErrInput, "-saccade_duration must be positive (got %g)",
             (double)saccade_duration);
  duration = saccade_duration > 0 ? saccade_duration : law_intercept + law_slope * alpha_deg;
  PetscCheck(duration > 0, comm, kErrInput,
             "the saccade duration must be positive (got %g s from -saccade_law_intercept %g + -saccade_law_slope %g "
             "x -alpha_deg %g)",
             (double)duration, (double)law_intercept, (double)law_slope, (double)alpha_deg);
  const struct {
    const char *name;
    PetscReal v;
  } positive[] = {{"-eye_radius", eye_radius},         {"-fluid_density", fluid_density},
                  {"-fluid_viscosity", fluid_viscosity}, {"-flap_length", flap_length},
                  {"-flap_thickness", flap_thickness},   {"-flap_youngs_modulus", flap_youngs_modulus}};
  for (const auto &p : positive)
    PetscCheck(p.v > 0, comm, kErrInput, "%s must be positive (got %g)", p.name, (double)p.v);
  PetscCheck(flap_density > fluid_density, comm, kErrInput,
             "-flap_density (%g) must exceed -fluid_density (%g): the model's flap inertia is rho_1 = (rho_s - rho_f) a",
             (double)flap_density, (double)fluid_density);
  PetscCheck(reynolds_override >= 0, comm, kErrInput, "-reynolds must be positive (got %g)", (double)reynolds_override);
  PetscCheck(gamma_override >= 0, comm, kErrInput, "-flap_gamma must be positive (got %g)", (double)gamma_override);

  const PetscReal L = flap_length;
  amplitude_dim = alpha_deg * kPi / 180.0 * eye_radius / 2.0;
  period_dim = 2.0 * duration;
  omega_dim = 2.0 * kPi / period_dim;
  velocity = omega_dim * amplitude_dim;
  bending_stiffness = flap_youngs_modulus * flap_thickness * flap_thickness * flap_thickness / 12.0;
  rho1 = (flap_density - fluid_density) * flap_thickness;
  reynolds_derived = fluid_density * velocity * L / fluid_viscosity;
  reynolds = reynolds_override > 0 ? reynolds_override : reynolds_derived;
  period = period_dim * velocity / L;
  amplitude = amplitude_dim / L;
  eps = rho1 / (fluid_density * L);
  gamma_derived = bending_stiffness / (rho1 * velocity * velocity * L * L);
  gamma = gamma_override > 0 ? gamma_override : gamma_derived;
  PetscFunctionReturn(PETSC_SUCCESS);
}

JsonObject PhysicalParameters::ToJson() const {
  JsonObject in, out;
  in.Add("alpha_deg", (double)alpha_deg).Add("saccade_duration_s", (double)duration);
  in.Add("eye_radius_m", (double)eye_radius).Add("fluid_density", (double)fluid_density);
  in.Add("fluid_viscosity", (double)fluid_viscosity).Add("flap_length_m", (double)flap_length);
  in.Add("flap_thickness_m", (double)flap_thickness).Add("flap_density", (double)flap_density);
  in.Add("flap_youngs_modulus", (double)flap_youngs_modulus);
  out.Add("reynolds", (double)reynolds).Add("reynolds_derived", (double)reynolds_derived);
  out.Add("period_T", (double)period).Add("amplitude_A_over_L", (double)amplitude);
  out.Add("gamma", (double)gamma).Add("gamma_derived", (double)gamma_derived).Add("eps", (double)eps);
  out.Add("wall_speed_U_m_per_s", (double)velocity).Add("period_D_s", (double)period_dim);
  out.Add("amplitude_A_m", (double)amplitude_dim).Add("bending_stiffness_Kb_Nm", (double)bending_stiffness);
  out.Add("rho1_kg_per_m2", (double)rho1);
  JsonObject o;
  o.Add("inputs", in).Add("derived", out);
  return o;
}

PetscReal PhysicalParameters::WallDisplacement(PetscReal t) const {
  return amplitude * std::sin(2 * kPi * t / period);
}
// With T = 2 pi A / L the velocity amplitude is 1 (the velocity scale is U).
PetscReal PhysicalParameters::WallVelocity(PetscReal t) const {
  const PetscReal w = 2 * kPi / period;
  return amplitude * w * std::cos(w * t);
}
PetscReal PhysicalParameters::WallAcceleration(PetscReal t) const {
  const PetscReal w = 2 * kPi / period;
  return -amplitude * w * w * std::sin(w * t);
}

}  // namespace rf
