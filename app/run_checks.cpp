// The checks across option groups, made after every group has read its options and before
// anything is computed or written (each message names the options and their values), and the
// plan they leave: which solves the run makes, which PETSc objects still read options.
#include <petscdmplex.h>

#include <cmath>

#include "app/run_phases.hpp"

namespace breakout {

namespace {

// Solid specimens (-mesh_geometry rectangle, solid_disc) have no hole: no 'well' for -darcy_P_w,
// no R_w for the Thiem field or the profile ray. With p = P_o on the whole boundary and no well,
// Darcy's solution is the uniform P_o: the run takes it as it is (no Darcy solve; -couple_flow
// thiem gives that field when P_w = P_o) and refuses what needs the hole.
PetscErrorCode CheckSolidSpecimen(MPI_Comm comm, const MeshOptions& mesh, const DarcyOptions& darcy,
                                  const MechanicsOptions& mech, const OutputOptions& out) {
  PetscFunctionBeginUser;
  if (!IsSolidSpecimen(mesh.kind)) PetscFunctionReturn(0);
  const char* g = SceneKindName(mesh.kind);
  const char* outers[] = {"pressure", "kirsch_exact", "far_field"};
  PetscCheck(darcy.P_w == darcy.P_o, comm, PETSC_ERR_USER_INPUT,
             "-mesh_geometry %s is a solid specimen with no well: its pore pressure is uniform, so -darcy_P_w (%g) must "
             "equal -darcy_P_o (%g); give -darcy_P_o 0 for a dry specimen",
             g, darcy.P_w, darcy.P_o);
  PetscCheck(darcy.fluxLabel.empty(), comm, PETSC_ERR_USER_INPUT,
             "-darcy_flux_label %s: -mesh_geometry %s is a solid specimen with no well, there is no Darcy solve on it "
             "(its pore pressure is the uniform -darcy_P_o)",
             darcy.fluxLabel.c_str(), g);
  PetscCheck(mech.kind == MechKind::None || mech.flow == coupling::PoreFlow::Thiem, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s: -mesh_geometry %s is a solid specimen with no well, there is no Darcy solve on it; "
             "use -couple_flow thiem with -darcy_P_w = -darcy_P_o (a uniform pore pressure)",
             coupling::PoreFlowName(mech.flow), g);
  PetscCheck(out.profile.empty(), comm, PETSC_ERR_USER_INPUT,
             "-output_profile %s: the profile ray runs from the hole wall (-mesh_R_w) outwards; -mesh_geometry %s is a "
             "solid specimen with no hole",
             out.profile.c_str(), g);
  PetscCheck(mech.kind == MechKind::None || mech.problem.wellPressure == 0, comm, PETSC_ERR_USER_INPUT,
             "-load_well_pressure %g: -mesh_geometry %s is a solid specimen with no well", mech.problem.wellPressure, g);
  PetscCheck(mech.kind == MechKind::None || mech.problem.outerLoad == ElasticityProblem::OuterLoad::Pressure, comm,
             PETSC_ERR_USER_INPUT,
             "-load_outer %s: the Kirsch traction and reference are for a hole; -mesh_geometry %s is a solid specimen "
             "with none (use -load_outer pressure)",
             outers[static_cast<int>(mech.problem.outerLoad)], g);
  PetscFunctionReturn(0);
}

// The two-way flow coupling needs the FDEM, P1 pressures, a well the cavity can join, one rank.
PetscErrorCode CheckCoupling(MPI_Comm comm, const RunOptions& o) {
  const auto& mechOpts = o.mech;
  const auto& coupleOpts = o.couple;
  PetscFunctionBeginUser;
  if (!coupleOpts.twoWay()) PetscFunctionReturn(0);
  const char* flow = coupling::PoreFlowName(mechOpts.flow);
  PetscCheck(mechOpts.kind == MechKind::Fdem, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s is the two-way coupling of an FDEM run: it needs -mech fdem (-mech %s has no fracture or "
             "cavity for the flow to follow; use -couple_flow darcy_once)",
             flow, mechOpts.kind == MechKind::Fe ? "fe" : "none");
  PetscCheck(o.darcy.degree == 1, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s needs -darcy_degree 1 (the seepage force and the cavity use the P1 vertex pressures), got %d",
             flow, o.darcy.degree);
  PetscCheck(!coupleOpts.cavity || o.darcy.fluxLabel != "well", comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s with -couple_cavity: the cavity joins the well's p = P_w boundary, but -darcy_flux_label "
             "well makes 'well' an inflow boundary; give -couple_cavity false or another flux label",
             flow);
  PetscFunctionReturn(0);
}

// Checkpoint and restart: the FDEM state on one rank, Thiem or one Darcy solve (issue 17).
PetscErrorCode CheckCheckpoint(MPI_Comm comm, int size, const RunOptions& o) {
  const auto& checkpoint = o.checkpoint;
  PetscFunctionBeginUser;
  const char* what = checkpoint.restartDir.empty() ? (checkpoint.every > 0 ? "-checkpoint_every" : "-checkpoint_wall")
                                                   : "-restart";
  const bool asked = checkpoint.wanted() || !checkpoint.restartDir.empty();
  PetscCheck(!asked || o.mech.kind == MechKind::Fdem, comm, PETSC_ERR_USER_INPUT,
             "%s: checkpoints are of FDEM runs (-mech fdem); this run has no time stepping to continue", what);
  PetscCheck(!asked || size == 1, comm, PETSC_ERR_USER_INPUT, "%s: the FDEM runs on one rank in this version (%d given)",
             what, size);
  PetscCheck(!asked || !o.couple.twoWay(), comm, PETSC_ERR_USER_INPUT,
             "%s: the two-way flow coupling (-couple_flow %s) keeps a Darcy state that checkpoints do not hold yet",
             what, coupling::PoreFlowName(o.mech.flow));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode CheckRunOptions(MPI_Comm comm, int size, const RunOptions& o) {
  PetscFunctionBeginUser;
  PetscCall(CheckSolidSpecimen(comm, o.mesh, o.darcy, o.mech, o.out));
  PetscCall(CheckCoupling(comm, o));
  PetscCall(CheckCheckpoint(comm, size, o));
  PetscCheck(!o.couple.twoWay() || size == 1, comm, PETSC_ERR_USER_INPUT,
             "-couple_flow %s: the FDEM runs on one rank in this version (%d ranks given)",
             coupling::PoreFlowName(o.mech.flow), size);
  PetscFunctionReturn(0);
}

RunPlan PlanRun(const RunOptions& o) {
  RunPlan plan;
  plan.mech = o.mech.kind != MechKind::None;
  plan.uniformPressure = o.darcy.P_w == o.darcy.P_o && o.darcy.fluxLabel.empty();
  plan.darcyMechanics = o.mech.flow != coupling::PoreFlow::Thiem;
  plan.runDarcy = (!plan.mech || plan.darcyMechanics) && !IsSolidSpecimen(o.mesh.kind);
  // The PETSc objects this run will create read their options later; an option under another
  // object's prefix (-mech_ksp_rtol in an FDEM run) has no reader and stops the run now.
  plan.pending = {{"dm_"}, {"petscpartitioner_"}};
  const bool staticFe = o.mech.kind == MechKind::Fe ||
                        (o.mech.kind == MechKind::Fdem && o.fdem.initialState == FdemOptions::InitialState::StaticFe);
  for (const char* solver : {"snes_", "ksp_", "pc_", "mat_"}) {
    if (plan.runDarcy) plan.pending.push_back({std::string("darcy_") + solver});
    if (staticFe) plan.pending.push_back({std::string("mech_") + solver});
  }
  if (o.mech.kind == MechKind::Fdem) plan.pending.push_back({"fdem_ts_"});
  return plan;
}

// The analytic Thiem field p(r) = P_w + (P_o - P_w) ln(r/R_w)/ln(R_o/R_w) solves Darcy's problem
// only on an annulus centred at the origin whose 'well' and 'outer' are the circles r = R_w and
// r = R_o of -mesh_R_w and -mesh_R_o. Checked on the mesh's own boundary vertices: every one within
// 1e-3 of its radius (the field's boundary values are then within about 1e-3 (P_o - P_w)/ln(R_o/R_w)).
PetscErrorCode CheckThiemApplies(const Mesh& mesh, bool stated) {
  MPI_Comm comm = PetscObjectComm((PetscObject)mesh.dm);
  PetscFunctionBeginUser;
  const double tolerance = 1e-3;
  const struct {
    const char* label;
    double R;
    const char* option;
  } walls[] = {{"well", mesh.geometry.R_w, "-mesh_R_w"}, {"outer", mesh.geometry.R_o, "-mesh_R_o"}};
  for (const auto& w : walls) {
    double range[2];
    PetscCall(LabelVertexRadii(mesh, w.label, range[0], range[1]));
    const bool fits = range[0] <= range[1] && std::fabs(range[0] - w.R) <= tolerance * w.R &&
                      std::fabs(range[1] - w.R) <= tolerance * w.R;
    PetscCheck(fits, comm, PETSC_ERR_USER_INPUT,
               "-couple_flow thiem%s: the analytic Thiem field needs a concentric annulus centred at the origin, "
               "'%s' the circle r = %s %g m, but the vertices of this mesh's '%s' lie at r = %g..%g m; use "
               "-couple_flow darcy_once (the Darcy solve on this mesh)",
               stated ? "" : " (the default)", w.label, w.option, w.R, w.label, range[0], range[1]);
  }
  PetscFunctionReturn(0);
}

}  // namespace breakout
