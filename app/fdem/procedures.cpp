// The laboratory procedures of an FDEM run (procedures.hpp).
#include "app/fdem/procedures.hpp"

#include <algorithm>
#include <cstdio>

#include "physics/fdem/system.hpp"

namespace breakout {

StagedLoadingRules StagedLoadingRules::From(const MechanicsOptions& m, double transit) {
  StagedLoadingRules r;
  r.confinement = m.problem.confinement;
  r.first = m.stageFirst, r.last = m.stageMax, r.increase = m.stageIncrease;
  r.kineticRatio = m.stageKineticRatio, r.transportPause = m.stageTransportPause;
  r.hold = m.stageHold > 0 ? m.stageHold : 20 * transit;
  r.rate = (m.stageRate > 0 ? m.stageRate : m.stageIncrease * m.stageMax / (10 * transit)) / m.problem.confinement;
  return r;
}

bool StagedLoading::check(double t, double dtCheck, std::size_t released, std::size_t loose, double K, double W,
                          bool& collapse) {
  const double P = rules.confinement, hold = rules.hold;
  bool changed = false;
  if (rampRate == 0) {  // the first stage: to the first level, or until production starts
    rampRate = rules.rate;
    target = rules.first > 0 ? rules.first : rules.last, phaseStart = t;
  }
  // The transport pause: a release (the fragments released so far, produced or loose, grew since
  // the last check, holds included) restarts the clock; the ramp waits while one is loose, for at
  // most a hold time from the latest release.
  if (released > looseSeen) looseSince = t;
  looseSeen = released;
  if (!holding) {
    const bool inTransit = rules.transportPause && loose > 0 && t - looseSince < hold;
    if ((W == 0 || K <= rules.kineticRatio * W) && !inTransit) lambda = std::min(target / P, lambda + rampRate * dtCheck);
    const bool onsetNow = rules.first == 0 && stage == 0 && lastRemoval == t;
    if (onsetNow) target = lambda * P;  // the lab: ramp until production starts, then hold
    if (onsetNow || lambda >= target / P * (1 - 1e-12)) holding = true, phaseStart = t, changed = true;
  } else if (t - std::max(phaseStart, lastRemoval) >= hold) {
    if (target >= rules.last * (1 - 1e-12)) {
      done = true;
    } else {
      target = std::min(target * (1 + rules.increase), rules.last);
      holding = false, phaseStart = t, ++stage, changed = true;
    }
  } else if (t - phaseStart > 10 * hold) {
    collapse = true;
  }
  return changed;
}

// Ramps: up to the last level at the ramp rate. Holds: each at least one hold time, and at most
// 10 (a stage still producing after 10 hold times is a collapse). Stages: known once the onset
// has set the first level; before it, at least the last one and at most those from the present
// level up.
void StagedLoading::timeLeft(double t, bool collapsed, double& least, double& most, int& stagesLeft) const {
  const double P = rules.confinement, hold = rules.hold;
  const double rate = rampRate > 0 ? rampRate : rules.rate, lastFactor = rules.last / P;
  least = most = 0, stagesLeft = 0;
  if (done || collapsed) return;
  const bool onsetKnown = rampRate > 0 && (rules.first > 0 || stage > 0 || target < rules.last * (1 - 1e-12));
  const double ramps = std::max(0.0, lastFactor - lambda) / rate;
  least = ramps + (holding ? std::max(0.0, hold - (t - std::max(phaseStart, lastRemoval))) : hold);
  most = ramps + (holding ? std::max(0.0, 10 * hold - (t - phaseStart)) : 10 * hold);
  auto stagesAbove = [&](double level) {
    int n = 0;
    for (; level < lastFactor * (1 - 1e-12); level = std::min(level * (1 + rules.increase), lastFactor)) ++n;
    return n;
  };
  if (onsetKnown) {
    stagesLeft = stagesAbove(target / P);
    least += stagesLeft * hold, most += stagesLeft * 10 * hold;
  } else {
    most += stagesAbove(std::max(lambda, 1e-3 * lastFactor)) * 10 * hold;
  }
}

void PlatenMeter::measure(const double* f, PetscInt step, double t, std::string* csv) {
  if (!platens || platens->empty()) return;
  if (peakStress.empty()) peakStress.assign(platens->size(), 0.0);
  if (peakForce.empty()) peakForce.assign(platens->size(), 0.0);
  std::string row;
  char buf[256];
  double meanStress = 0, meanForce = 0;
  for (size_t k = 0; k < platens->size(); ++k) {
    const FdemPlaten& p = (*platens)[k];
    double sum = 0;
    for (std::int32_t n : p.nodes) sum += f[2 * n + p.component];
    const double reaction = -sum;  // what the platen applies [N/m]
    // Compressive positive: the platen pushes against its direction of motion's opposite side.
    const double stress = (p.velocity < 0 ? -reaction : reaction) / p.width;
    peakStress[k] = std::max(peakStress[k], stress);
    peakForce[k] = std::max(peakForce[k], stress * p.width);
    meanStress += stress / platens->size(), meanForce += stress * p.width / platens->size();
    std::snprintf(buf, sizeof buf, "%.9g,%" PetscInt_FMT ",%s,%.9g,%.9g,%.9g\n", t, step, p.label.c_str(), p.velocity * t,
                  reaction, stress);
    row += buf;
  }
  peakMeanStress = std::max(peakMeanStress, meanStress);
  peakMeanForce = std::max(peakMeanForce, meanForce);
  if (csv) {
    if (csv->empty()) *csv = "t_s,step,label,displacement_m,reaction_N_per_m,stress_Pa\n";
    *csv += row;
  }
}

void AppendSolidsRow(std::string& csv, const fdem::FdemSystem& sys, const FdemTsRun::Fragments& g, double t,
                     double confinement, PetscInt step, int stage) {
  const fdem::FractureCounters& f = sys.fracture();
  if (csv.empty())
    csv = "t_s,confinement_Pa,removed_elements,removed_area_m2,solids_percent,broken_joints,step,stage,"
          "kinetic_J,strain_J,fracture_J,friction_J,loose_fragments,loose_area_m2,in_hole_area_m2,"
          "produced_fragments\n";
  char row[640];
  std::snprintf(row, sizeof row,
                "%.9g,%.9g,%zu,%.9g,%.9g,%zu,%" PetscInt_FMT ",%d,%.6g,%.6g,%.6g,%.6g,%zu,%.9g,%.9g,%zu\n", t,
                confinement, f.removedElements, f.removedArea, 100.0 * f.removedArea / f.intactArea, f.brokenJoints, step,
                stage, sys.kineticEnergy(), sys.strainEnergy(), sys.fractureDissipated(), f.frictionDissipated, g.loose,
                g.looseArea, g.inHoleArea, g.produced);
  csv += row;
}

void AppendSpeedRow(std::string& csv, const fdem::FdemSystem& sys, PetscInt step, double t, double wall) {
  const fdem::FractureCounters& f = sys.fracture();
  if (csv.empty())
    csv = "step,t_s,wall_s,elements,joints,broken_joints,contact_pairs,contact_touching,contact_searches\n";
  char row[256];
  std::snprintf(row, sizeof row, "%" PetscInt_FMT ",%.9g,%.6f,%zu,%zu,%zu,%zu,%zu,%zu\n", step, t, wall, sys.elements(),
                sys.joints(), f.brokenJoints, f.contactPairs, f.contactTouching, f.contactSearches);
  csv += row;
}

PetscErrorCode CensusFragments(fdem::FdemSystem& sys, fdem::FragmentCensus& census, FdemTsRun::Fragments& s, double t,
                               double loadFactor, double holeRadius, bool transport, std::size_t& removed) {
  PetscFunctionBeginUser;
  sys.fragments(census);
  s.loose = s.looseElements = 0, s.looseArea = s.inHoleArea = s.speedMax = 0;
  if (census.count() && std::isnan(s.firstLooseTime)) s.firstLooseTime = t, s.firstLooseLoadFactor = loadFactor;
  for (std::size_t f = 0; f < census.count(); ++f) {
    const std::size_t elements = census.start[f + 1] - census.start[f];
    const bool inHole = sys.fragmentInHole(census, f, 0.0, 0.0, holeRadius);
    if (inHole && std::isnan(s.firstInHoleTime)) {
      s.firstInHoleTime = t, s.firstInHoleLoadFactor = loadFactor;
      if (!transport)  // the transport definition's onset, measured beside the circle's
        PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                              "fdem: a loose fragment (%zu element%s) is inside the hole at t = %.4e s, load factor "
                              "%.4g: the onset by transport (-fdem_produced transport), not removed here\n",
                              elements, elements == 1 ? "" : "s", t, s.firstInHoleLoadFactor));
    }
    if (inHole && transport) {
      removed += sys.removeElements(&census.elements[census.start[f]], elements);
      ++s.produced, s.producedElements += elements;
      s.producedElementsMax = std::max(s.producedElementsMax, elements);
      s.producedAreaMax = std::max(s.producedAreaMax, census.area[f]);
      continue;
    }
    ++s.loose, s.looseElements += elements, s.looseArea += census.area[f];
    if (inHole) s.inHoleArea += census.area[f];
    s.speedMax = std::max(s.speedMax, census.speed(f));
  }
  PetscFunctionReturn(0);
}

EnergyBalance Balance(const fdem::FdemSystem& sys) {
  EnergyBalance e;
  e.kinetic = sys.kineticEnergy(), e.strain = sys.strainEnergy();
  e.external = sys.energy().external, e.damping = sys.energy().damping;
  e.fracture = sys.fractureDissipated(), e.friction = sys.fracture().frictionDissipated;
  e.removed = sys.fracture().removedEnergy;
  const double stored = e.kinetic + e.strain + e.fracture + e.friction + e.removed;
  // A run started loaded (-fdem_initial_state static_fe), and the joints inserted as the zone grew.
  const double initial = sys.energy().initial + sys.energy().inserted;
  e.error = std::fabs(initial + e.external - e.damping - stored) /
            std::max(std::fabs(e.external) + std::fabs(initial), 1e-300);
  return e;
}

Breakout MeasureBreakout(const fdem::FdemSystem& sys, const fdem::FdemMesh& fm, double holeRadius) {
  std::vector<double> damage, broken, mode, removed;
  sys.elementFractureFields(damage, broken, mode, removed);
  Breakout b;
  double c2 = 0, s2 = 0, rMax = 0;
  for (std::size_t e = 0; e < sys.elements(); ++e) {
    if (broken[e] == 0 && removed[e] == 0) continue;
    const std::int32_t* t = &fm.triangles[3 * e];
    const double x = (fm.x0[2 * t[0]] + fm.x0[2 * t[1]] + fm.x0[2 * t[2]]) / 3;
    const double y = (fm.x0[2 * t[0] + 1] + fm.x0[2 * t[1] + 1] + fm.x0[2 * t[2] + 1]) / 3;
    const double th = std::atan2(y, x);
    c2 += std::cos(2 * th), s2 += std::sin(2 * th);
    rMax = std::max(rMax, std::hypot(x, y));
    ++b.elements;
  }
  if (b.elements == 0) return b;
  const double R = std::hypot(c2, s2) / b.elements;
  b.azimuthDeg = 0.5 * std::atan2(s2, c2) * 180 / M_PI;
  b.spreadDeg = R > 0 ? 0.5 * std::sqrt(-2 * std::log(R)) * 180 / M_PI : 90;
  b.depth = rMax - holeRadius;
  return b;
}

RingFractions WallAndZoneEdgeRings(const fdem::FdemSystem& sys, const fdem::FdemMesh& fm, double holeRadius) {
  RingFractions out;
  const std::size_t ne = fm.elements();
  std::vector<std::uint8_t> edge(ne, 0);
  const auto& je = sys.jointElements();  // the zone as it is now (it may have grown)
  for (std::size_t j = 0; 2 * j + 1 < je.size(); ++j) {
    const auto e1 = je[2 * j], e2 = je[2 * j + 1];
    if (sys.inZone(e1) != sys.inZone(e2)) edge[sys.inZone(e1) ? e1 : e2] = 1;
  }
  std::vector<double> damage, broken, mode, removed;
  sys.elementFractureFields(damage, broken, mode, removed);
  std::size_t wallBroken = 0, edgeBroken = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    if (!sys.inZone(e)) continue;
    bool atWall = false;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = fm.triangles[3 * e + k];
      atWall |= std::hypot(fm.x0[2 * n], fm.x0[2 * n + 1]) <= holeRadius * (1 + 1e-6);
    }
    const bool isBroken = broken[e] > 0 || removed[e] > 0;
    if (atWall) ++out.wallElements, wallBroken += isBroken;
    if (edge[e]) ++out.edgeElements, edgeBroken += isBroken;
  }
  if (out.wallElements) out.wall = static_cast<double>(wallBroken) / out.wallElements;
  if (out.edgeElements) out.edge = static_cast<double>(edgeBroken) / out.edgeElements;
  return out;
}

std::string FormatMpa(double pa) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g MPa", pa / 1e6);
  return buf;
}

}  // namespace breakout
