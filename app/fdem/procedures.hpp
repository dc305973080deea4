// The laboratory procedures an FDEM run applies after its steps, each on its own and testable
// without a run (Kratos' sand-production process is the pattern): the staged confinement of the
// TWC test, the platens' reactions, the solids count and the fragment census, the energy ledger,
// and the breakout's measurement at the end. IntegrateFdem (integrate.cpp) calls them at every
// check; their state is archived with the run's (checkpoint.hpp).
#pragma once
#include <petscsys.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "app/mechanics.hpp"
#include "physics/fdem/fragments.hpp"
#include "physics/fdem/model.hpp"

namespace breakout {

namespace fdem {
class FdemSystem;
}

// The staged confinement (docs/fracture.md, report 5.2): the load factor lambda (confinement /
// -load_confinement) ramps at a rate, pausing while the rock is not quasi-static (E_k/E_s above
// -load_stage_kinetic_ratio) and, with -load_stage_transport_pause, while a fragment cut loose
// travels to the hole (for at most one hold from the latest release). A ramp ends at its stage's
// level, or at the onset of production when no first level is given (the laboratory's rule: ramp
// until production starts, then hold). A hold ends after one hold time without removal; the next
// level is (1 + increase) times this one, up to the last. Still producing after 10 hold times is
// a collapse.
struct StagedLoadingRules {
  double confinement = 0;    // -load_confinement [Pa]: lambda = 1 there
  double first = 0;          // -load_stage_first [Pa] (0: ramp until the onset)
  double last = 0;           // -load_stage_max [Pa]
  double increase = 0.1;     // -load_stage_increase
  double kineticRatio = 1e-3;  // -load_stage_kinetic_ratio
  bool transportPause = false;  // -load_stage_transport_pause
  double hold = 0;           // [s] -load_stage_hold, else 20 P-wave transits
  double rate = 0;           // [1/s] of lambda: -load_stage_rate / P, else increase x last per 10 transits
  // The rules of the options, with the P-wave transit time of the domain [s] as the time scale.
  static StagedLoadingRules From(const MechanicsOptions& m, double transit);
};

struct StagedLoading {
  StagedLoadingRules rules;
  double lambda = 0;                // the load factor now
  int stage = 0;                    // 0-based
  bool holding = false, done = false;
  double target = 0;                // this stage's level [Pa]
  double rampRate = 0;              // 0 until the first check
  double phaseStart = 0;            // when the present ramp or hold began [s]
  double lastRemoval = -INFINITY;   // the latest removal [s] (set by the caller)
  double looseSince = -INFINITY;    // the latest release of a fragment [s]
  std::size_t looseSeen = 0;        // fragments released (produced or loose) at the last check

  bool ramping() const { return !holding; }
  // One check at time t, dtCheck after the previous one. `released`: the fragments released so
  // far, produced or loose; `loose`: those still loose; K, W: the kinetic and strain energy (read
  // while ramping only). Returns whether a ramp or hold began; sets `collapse` when production has
  // not stopped for 10 hold times.
  bool check(double t, double dtCheck, std::size_t released, std::size_t loose, double K, double W, bool& collapse);
  // Bounds on the simulated time the schedule still needs [s]; `stagesLeft`: the stages after this
  // one once they are known (else 0). Ramp pauses are not counted (unbounded in principle).
  void timeLeft(double t, bool collapsed, double& least, double& most, int& stagesLeft) const;

  template <class Ar>
  void archive(Ar& ar) {
    ar(lambda, stage, holding, done, target, rampRate, phaseStart, lastRemoval, looseSince, looseSeen);
  }
};

// The platens (-load_velocity): each driven label's reaction as a compressive stress over its
// width, their peaks, and the peak of their mean at one time (a stress wave raises one platen
// while it unloads the other; the mean is the specimen's quasi-static load).
struct PlatenMeter {
  const std::vector<FdemPlaten>* platens = nullptr;
  std::vector<double> peakStress, peakForce;  // [Pa], [N/m] per platen
  double peakMeanStress = 0, peakMeanForce = 0;
  // Reads the reactions from the forces of the last step f (2 per node: internal, contact and
  // constant, what a driven boundary balances; FdemSystem::lastForces); appends rows to csv (if
  // given).
  void measure(const double* f, PetscInt step, double t, std::string* csv);
  template <class Ar>
  void archive(Ar& ar) {
    ar(peakStress, peakForce, peakMeanStress, peakMeanForce);
  }
};

// A row of solids.csv (the header on the first): removal, broken joints, energies and the
// fragments of the last census, at confinement [Pa].
// A row of speed.csv (-fdem_speed_log): step, t_s, wall_s (since the integration started), the
// elements and joints in the system, broken joints, and the contact's pairs in the list, pairs
// touching at the last step, and searches so far (the header on the first row).
void AppendSpeedRow(std::string& csv, const fdem::FdemSystem& sys, PetscInt step, double t, double wall);
void AppendSolidsRow(std::string& csv, const fdem::FdemSystem& sys, const FdemTsRun::Fragments& fragments, double t,
                     double confinement, PetscInt step, int stage);

// The fragment census (fragments.hpp) at a check: the loose fragments, the first loose and the
// first in the hole, and with `transport` the removal of those half in the hole (their elements
// added to `removed`).
PetscErrorCode CensusFragments(fdem::FdemSystem& sys, fdem::FragmentCensus& census, FdemTsRun::Fragments& s, double t,
                               double loadFactor, double holeRadius, bool transport, std::size_t& removed);

// The energy ledger of the run so far (system.hpp, EnergyLedger): the error is
// |initial + external - damping - (kinetic + strain + fracture + friction + removed)| /
// (|external| + |initial|).
struct EnergyBalance {
  double kinetic, strain, external, damping, fracture, friction, removed, error;
};
EnergyBalance Balance(const fdem::FdemSystem& sys);

// Where the wall broke: the elements with a fully broken joint (or removed), at their reference
// centroids. The azimuth is the axial mean (of 2 theta: a breakout has two opposite lobes, so the
// angle counts mod 180 deg) from +x in (-90, 90]; the spread is the axial circular standard
// deviation, sqrt(-2 ln R)/2 with R the mean resultant length of 2 theta; the depth is the
// largest radius among them minus the hole radius.
struct Breakout {
  std::size_t elements = 0;
  double azimuthDeg = NAN, spreadDeg = NAN, depth = NAN;
};
Breakout MeasureBreakout(const fdem::FdemSystem& sys, const fdem::FdemMesh& fm, double holeRadius);

// The fraction of broken elements (an element with a fully broken joint, or removed) in the ring
// at the hole's wall (fracture-zone elements with a vertex on r = R_w) and in the ring at the
// fracture zone's edge (zone elements with a joint to the continuum). Where the edge's ring breaks
// more than the wall's, the fixed zone, not the rock, shapes the failure (docs/prediction.md).
struct RingFractions {
  double wall = NAN, edge = NAN;
  std::size_t wallElements = 0, edgeElements = 0;
};
RingFractions WallAndZoneEdgeRings(const fdem::FdemSystem& sys, const fdem::FdemMesh& fm, double holeRadius);

std::string FormatMpa(double pa);  // "8.243 MPa"

}  // namespace breakout
