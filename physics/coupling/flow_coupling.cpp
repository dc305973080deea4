#include "physics/coupling/flow_coupling.hpp"

#include <petscdmplex.h>

#include <algorithm>
#include <cmath>

#include "breakout/util.hpp"
#include "physics/fdem/loads.hpp"

namespace breakout::coupling {

const char* FractureKLawName(FractureKLaw law) {
  switch (law) {
    case FractureKLaw::Cubic: return "cubic";
    case FractureKLaw::Damage: return "damage";
    default: return "none";
  }
}

PetscErrorCode CouplingOptionsFromOptions(MPI_Comm comm, CouplingOptions& o) {
  static const char* laws[] = {"cubic", "damage", "none"};
  PetscInt law = o.kLaw == FractureKLaw::Cubic ? 0 : o.kLaw == FractureKLaw::Damage ? 1 : 2;
  PetscBool cavity = o.cavity ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "couple_", "Two-way hydro-mechanical coupling (-couple_flow darcy, darcy_tight)", "breakout");
  PetscCall(PetscOptionsEList("-k_law",
                              "How a cell's permeability follows its damaged and broken joints: cubic (the parallel-"
                              "plate law w^3/12 smeared over the cells beside the joint), damage (k exp(beta D)), none",
                              "", laws, 3, laws[law], &law, nullptr));
  PetscCall(PetscOptionsReal("-k_max", "Cap on a cell's permeability (largest eigenvalue) [m^2]; 0: 1e6 x the rock's largest",
                             "", o.kMax, &o.kMax, nullptr));
  PetscCall(PetscOptionsReal("-k_change",
                             "Re-solve the flow when a cell's permeability changed by more than this fraction since the "
                             "last solve",
                             "", o.kChange, &o.kChange, nullptr));
  PetscCall(PetscOptionsInt("-interval", "FDEM steps between two checks of the permeability (the re-solve interval)", "",
                            o.interval, &o.interval, nullptr));
  PetscCall(PetscOptionsReal("-k_damage_beta", "Damage law: k = k_rock exp(beta D), D the cell's largest joint damage",
                             "", o.damageBeta, &o.damageBeta, nullptr));
  PetscCall(PetscOptionsBool("-cavity",
                             "Removed cells, and fragments loose inside the hole, join the well boundary (p = P_w on their "
                             "vertices, the well pressure on the new wall)",
                             "", cavity, &cavity, nullptr));
  PetscOptionsEnd();
  o.kLaw = law == 0 ? FractureKLaw::Cubic : law == 1 ? FractureKLaw::Damage : FractureKLaw::None;
  o.cavity = cavity;
  PetscCheck(o.kChange > 0 && std::isfinite(o.kChange), comm, PETSC_ERR_USER_INPUT,
             "-couple_k_change must be > 0 (a relative change of permeability), got %g", o.kChange);
  PetscCheck(o.interval > 0, comm, PETSC_ERR_USER_INPUT, "-couple_interval must be > 0 (steps), got %" PetscInt_FMT,
             o.interval);
  PetscCheck(o.kMax >= 0 && std::isfinite(o.kMax), comm, PETSC_ERR_USER_INPUT,
             "-couple_k_max must be >= 0 (0: 1e6 x the rock's permeability), got %g", o.kMax);
  PetscCheck(o.damageBeta >= 0 && std::isfinite(o.damageBeta), comm, PETSC_ERR_USER_INPUT,
             "-couple_k_damage_beta must be >= 0, got %g", o.damageBeta);
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::setup(const Mesh& mesh, DarcySolver& darcy, const PermeabilityField& rock,
                                   const CouplingOptions& o) {
  PetscFunctionBeginUser;
  mesh_ = &mesh, darcy_ = &darcy, opts_ = o;
  rock_ = rock.tensor;
  used_ = current_ = rock_;
  const std::size_t nc = rock_.size() / 3;
  double kRock = 0;
  for (std::size_t c = 0; c < nc; ++c) kRock = std::max(kRock, LargestEigenvalue(&rock_[3 * c]));
  if (opts_.kMax == 0) opts_.kMax = 1e6 * kRock;
  inCavity_.assign(nc, 0);
  stats_.kMaxCell = kRock;
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::attach(fdem::FdemSystem& sys, const fdem::FdemMesh& fm, const ElasticityProblem& p,
                                    std::vector<double>* elementPressure) {
  PetscFunctionBeginUser;
  PetscCheck(mesh_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "FlowCoupling::attach before setup");
  PetscCheck(fm.elements() == inCavity_.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "FlowCoupling: %zu FDEM elements for %zu flow cells (the FDEM runs on one rank)", fm.elements(),
             inCavity_.size());
  PetscCheck(!p.vertexPressure.empty(), PETSC_COMM_SELF, PETSC_ERR_ORDER,
             "FlowCoupling: the mechanics' problem holds no Darcy pressure (solve once before attaching)");
  sys_ = &sys, fm_ = &fm, problem_ = p, elementPressure_ = elementPressure;
  baseExternal_ = sys.externalForce();
  cellArea_.resize(inCavity_.size());  // element e is cell e: its reference area is the cell's
  for (std::size_t e = 0; e < cellArea_.size(); ++e) cellArea_[e] = sys.references()[e].area0;
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::evaluatePermeability(std::vector<double>& tensor) {
  PetscFunctionBeginUser;
  const fdem::FdemSystem& sys = *sys_;
  FractureKInput in;
  in.law = opts_.kLaw, in.kMax = opts_.kMax, in.damageBeta = opts_.damageBeta;
  in.joints = sys.joints();
  in.joint = sys.jointList().data();
  in.jointElements = sys.jointElements().data();
  in.damage = sys.jointState().damage.data();
  in.broken = sys.jointState().broken.data();
  in.x = sys.x(), in.x0 = sys.x0().data();
  in.cellArea = cellArea_.data();
  in.matrix = rock_.data();
  // The cavity's cells and, with -couple_cavity false, the removed ones: their joints are walls.
  cavityMask_.resize(inCavity_.size());
  for (std::size_t e = 0; e < inCavity_.size(); ++e) cavityMask_[e] = inCavity_[e] || sys.removed(e);
  in.cellRemoved = cavityMask_.data();
  stats_.cappedCells = FracturePermeability(in, cellArea_.size(), tensor);
  double kMax = 0;
  for (std::size_t c = 0; c < cellArea_.size(); ++c) kMax = std::max(kMax, LargestEigenvalue(&tensor[3 * c]));
  stats_.kMaxCell = kMax;
  ++stats_.checks;
  PetscFunctionReturn(0);
}

// Cells removed since the last call: their closure (vertices and edges) joins 'well', the Darcy
// problem is rebuilt on it, and the well pressure acts on the faces between the cavity and the
// elements still in place (plus the original wall faces that remain).
PetscErrorCode FlowCoupling::growCavity() {
  DM dm = mesh_->dm;
  DMLabel label;
  PetscInt cStart, cEnd;
  PetscFunctionBeginUser;
  std::vector<PetscInt> values;
  PetscCall(DMGetLabel(dm, "well", &label));
  PetscCall(LabelValuesAllRanks(dm, "well", values));
  PetscCheck(label && !values.empty(), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
             "the cavity needs the mesh label 'well' (-couple_cavity)");
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cStart, &cEnd));
  std::size_t added = 0;
  for (std::size_t e = 0; e < inCavity_.size(); ++e) {
    if (inCavity_[e] || !(sys_->removed(e) || (e < loose_.size() && loose_[e]))) continue;
    inCavity_[e] = 1, ++added;
    PetscInt n, *closure = nullptr;
    PetscCall(DMPlexGetTransitiveClosure(dm, cStart + static_cast<PetscInt>(e), PETSC_TRUE, &n, &closure));
    for (PetscInt i = 1; i < n; ++i) {  // closure[0] is the cell itself
      PetscInt current;
      PetscCall(DMLabelGetValue(label, closure[2 * i], &current));
      if (current < 0) PetscCall(DMLabelSetValue(label, closure[2 * i], values[0]));  // already on the wall: kept
    }
    PetscCall(DMPlexRestoreTransitiveClosure(dm, cStart + static_cast<PetscInt>(e), PETSC_TRUE, &n, &closure));
  }
  if (!added) PetscFunctionReturn(0);
  stats_.cavityCells += added;
  ++stats_.cavityUpdates;
  PetscCall(darcy_->rebuild());

  // The wall tractions: the boundary loads as at the start, plus the well pressure on every face
  // between a removed element and one in place; nothing on the removed elements' nodes.
  std::vector<double>& f = sys_->externalForce();
  f = baseExternal_;
  const double wall = fdem::WellSkeletonPressure(problem_);
  if (wall != 0) {
    std::vector<fdem::BoundarySegment> faces;
    const auto& E = sys_->jointElements();
    for (std::size_t j = 0; j < sys_->joints(); ++j) {
      const bool r1 = inCavity_[E[2 * j]], r2 = inCavity_[E[2 * j + 1]];
      if (r1 == r2) continue;
      const fdem::Joint& J = sys_->jointList()[j];
      // The edge counter-clockwise in the element in place: a1 -> b1 in element 1, b2 -> a2 in 2.
      faces.push_back(r2 ? fdem::BoundarySegment{J.a1, J.b1, E[2 * j]} : fdem::BoundarySegment{J.b2, J.a2, E[2 * j + 1]});
    }
    fdem::AddPressureOnSegments(fm_->x0, faces, wall, f.data());
  }
  for (std::size_t e = 0; e < inCavity_.size(); ++e)
    if (inCavity_[e])
      for (int k = 0; k < 3; ++k) f[2 * fm_->triangles[3 * e + k]] = f[2 * fm_->triangles[3 * e + k] + 1] = 0.0;
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::solveAndForce() {
  PetscFunctionBeginUser;
  for (std::size_t c = 0; c < cellArea_.size(); ++c)
    PetscCheck(std::isfinite(current_[3 * c]) && std::isfinite(current_[3 * c + 1]) && std::isfinite(current_[3 * c + 2]),
               PETSC_COMM_SELF, PETSC_ERR_FP, "the fracture permeability of cell %zu is not finite (-couple_k_law %s)", c,
               FractureKLawName(opts_.kLaw));
  PetscCall(darcy_->setPermeability(PermeabilityField{current_, {}, true, ""}));
  const double t0 = WallTime();
  PetscCall(darcy_->solve());
  stats_.solveSeconds += WallTime() - t0;
  ++stats_.solves;
  used_ = current_;
  PetscCall(darcy_->vertexPressure(problem_.vertexPressure));
  PetscCall(fdem::SeepageForce(*mesh_, *fm_, problem_, *sys_));
  if (elementPressure_)
    for (std::size_t c = 0; c < elementPressure_->size(); ++c) {
      const PetscInt* v = &mesh_->cellVertices[3 * c];
      (*elementPressure_)[c] =
          (problem_.vertexPressure[v[0]] + problem_.vertexPressure[v[1]] + problem_.vertexPressure[v[2]]) / 3;
    }
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::finish() {
  PetscFunctionBeginUser;
  DarcyFluxes flux;  // not after every solve: the label sums cost as much as a small solve
  PetscCall(darcy_->computeFluxes(flux));
  stats_.massBalance = flux.massBalance;
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::afterStep(PetscInt step) {
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  // Tight: a solve after every step in which the cavity or any cell's tensor changed at all. A
  // step that changed neither would solve the same system again: a Newton correction of the last
  // solution's rounding-level residual, which moves the pressure by ~1e-15 of its range
  // (Coupling.TightReSolvesAfterEveryChange...). Skipping it saves the solves before the first
  // damage and while the openings stand still.
  bool solve = false;
  // The cavity: a removal (counted, so checked every step), a fragment loose in the hole (looked
  // for at the permeability checks).
  const bool check = opts_.tight() || step % opts_.interval == 0;
  if (opts_.cavity && (sys_->fracture().removedElements > removedSeen_ || (check && anyNewLooseInHole()))) {
    removedSeen_ = sys_->fracture().removedElements;
    const std::size_t before = stats_.cavityCells;
    PetscCall(growCavity());
    solve = solve || stats_.cavityCells > before;
  }
  if (solve || check) {
    PetscCall(evaluatePermeability(current_));
    // A cell changed if its tensor moved by more than k_change of the one the last solve used,
    // in the spectral norm of the difference (a crack along the weak axis of an anisotropic rock
    // changes the tensor without changing its largest eigenvalue).
    const double threshold = opts_.tight() ? 0.0 : opts_.kChange;
    for (std::size_t c = 0; c < cellArea_.size() && !solve; ++c) {
      const double* a = &current_[3 * c];
      const double* b = &used_[3 * c];
      const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
      solve = SpectralNorm(d) > threshold * LargestEigenvalue(b);
    }
  }
  if (solve) PetscCall(solveAndForce());
  stats_.seconds += WallTime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode FlowCoupling::resolveNow() {
  PetscFunctionBeginUser;
  const double t0 = WallTime();
  if (opts_.cavity) {
    findLooseInHole();
    PetscCall(growCavity());
  }
  PetscCall(evaluatePermeability(current_));
  PetscCall(solveAndForce());
  stats_.seconds += WallTime() - t0;
  PetscFunctionReturn(0);
}

// Fragments loose inside the hole (fragments.hpp): the pieces no longer held by the rock with at
// least half of their area within R_w, the definition of produced by transport. Their cells (the places
// they came from: the flow mesh is the reference configuration) are open to the hole's fluid.
void FlowCoupling::findLooseInHole() {
  loose_.assign(inCavity_.size(), 0);
  if (mesh_->geometry.R_w <= 0) return;
  sys_->fragments(census_);
  for (std::size_t f = 0; f < census_.count(); ++f)
    if (sys_->fragmentInHole(census_, f, 0.0, 0.0, mesh_->geometry.R_w))
      for (std::int32_t i = census_.start[f]; i < census_.start[f + 1]; ++i) loose_[census_.elements[i]] = 1;
}

bool FlowCoupling::anyNewLooseInHole() {
  findLooseInHole();
  for (std::size_t e = 0; e < inCavity_.size(); ++e)
    if (loose_[e] && !inCavity_[e]) return true;
  return false;
}

std::vector<double> FlowCoupling::cellPermeability() const {
  std::vector<double> k(current_.size() / 3);
  for (std::size_t c = 0; c < k.size(); ++c) k[c] = LargestEigenvalue(&current_[3 * c]);
  return k;
}

}  // namespace breakout::coupling
