// Joint laws: what a law is to the FDEM system, and the registry that finds one by name.
//
// A law is one file (physics/fdem/laws/<name>.hpp) holding one struct with
//   kName, kHelp, kBreaks       its registry name, a line for -fdem_joint_law's help, and whether
//                               it softens and breaks (a run with a law that never breaks counts
//                               no fracture, contact or solids, and compares with the elastic
//                               references);
//   Parameters                  its own parameters with their defaults, and visit(), which names
//                               each option with its help text (ParameterVisitor: the application
//                               reads them as PETSc options with the -fdem_ prefix, and
//                               docs/options.md lists them);
//   Check(Parameters)           "" or a message that names the option and its value;
//   Material, MakeMaterial      what its kernel reads, built once per run from the joints' shared
//                               material (p_n, p_t, f_t: the time step and the contact penalty read
//                               them too) and its parameters;
//   Forces, StoredEnergy        the kernel over joints [begin, end) (adds to f, updates the state,
//                               returns the ends that broke; adds to state.onsets the ends whose
//                               damage first became positive), and the energy stored in them;
// and, for a law that breaks,
//   Strength(Material)          its Mohr-Coulomb strength (c, tan phi, f_t): the zone's growth
//                               converts elements as their stress approaches it, and contact
//                               takes tan phi as its default friction;
//   InsertionOffsets            the offsets (delta_0, s_0) of an intact end that start it at given
//                               tractions: a joint inserted into loaded rock (the zone's growth)
//                               then starts without a force jump (false: held below the peak).
// It joins the registry in one line: JointLawEntryFor<Law>() in the list of joint_laws.cpp, or
// RegisterJointLaw<Law>() at start-up (tests/test_joint_law.cpp registers one of its own). The
// hot loop stays plain: the system calls the kernel through one function pointer per step, with
// the material behind a const void* (PETSc's XXXRegister pattern), no virtual call per joint.
#pragma once
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "physics/fdem/joint.hpp"

namespace breakout::fdem {

// The slider of a damaged end: its offset s_p (NaN while the end is intact) and the shear
// traction of its last evaluation (for the booking of a slide, laws/munjiza_mixed.hpp).
struct SliderState {
  double offset = std::numeric_limits<double>::quiet_NaN();
  double tau = 0;
};

// Per-joint state, a struct of arrays owned by the system.
struct JointState {
  std::vector<double> damage;         // 2 per joint: D_max of end 0 (a1/a2) and end 1 (b1/b2); 1 once broken
  std::vector<std::uint8_t> broken;   // per joint: bit 0 end 0 broken, bit 1 end 1 broken
  std::vector<std::uint8_t> mode;     // per joint: FailureMode of the first end to break (0 none, 1 I, 2 II, 3 mixed)
  std::vector<double> failureTime;    // per joint: time the first end broke; NaN while no end is broken
  std::vector<double> dissipated;     // per joint: fracture energy dissipated [J/m of thickness]
  std::vector<SliderState> slider;    // 2 per joint: the slider of a damaged end (offset NaN while intact)
  std::size_t onsets = 0;             // ends whose damage has become positive (a running count)
  // Reference offsets of the joints [offsetBegin, size()): 4 per joint, (delta_0, s_0) of end 0
  // then end 1, added to the measured opening and slip. A joint inserted into a loaded continuum
  // (the zone's growth, system.hpp) starts with the offsets whose tractions are the continuum's, so
  // its force does not jump; the offsets then relax to zero. Joints before offsetBegin have none
  // (the hot loop does not read them).
  std::vector<double> offset;
  std::size_t offsetBegin = static_cast<std::size_t>(-1);
  void resize(std::size_t joints) {
    offset.resize(4 * joints, 0.0);
    damage.resize(2 * joints, 0.0);
    slider.resize(2 * joints);
    broken.resize(joints, 0);
    mode.resize(joints, 0);
    failureTime.resize(joints, std::numeric_limits<double>::quiet_NaN());
    dissipated.resize(joints, 0.0);
  }
  std::size_t size() const { return broken.size(); }
  bool jointBroken(std::size_t j) const { return broken[j] == 3; }  // both ends: contact takes over
  template <class Ar>
  void archive(Ar& ar) {  // checkpoint and restart (breakout/archive.hpp)
    ar(damage, broken, mode, failureTime, dissipated, slider, onsets, offset, offsetBegin);
  }
};

// How a law names its options (Parameters::visit). option: the name after the -fdem_ prefix,
// e.g. "-GI"; value: in, the default; out, what the options say.
class ParameterVisitor {
 public:
  virtual ~ParameterVisitor() = default;
  virtual void real(const char* option, const char* help, double& value) = 0;
  virtual void choice(const char* option, const char* help, const char* const* names, int count, int& value) = 0;
};

// A law's Mohr-Coulomb strength with a tension cut-off.
struct JointStrength {
  double cohesion = 0, tanPhi = 0, ft = 0;
};

using JointLawKernel = std::size_t (*)(std::size_t begin, std::size_t end, const Joint*, const void* material,
                                       JointState&, const double* x, double* f, double time);
using JointLawEnergy = double (*)(std::size_t begin, std::size_t end, const Joint*, const void* material,
                                  const JointState&, const double* x);
using JointLawOffsets = bool (*)(const void* material, double h, double sigma, double tau, double& delta0,
                                 double& s0);

// One address per type: what a law's type-erased parameters are checked against (not const, so
// that no linker folds two of them into one).
template <class T>
inline char kTypeTag = 0;

// A registered law, its types erased: what the registry holds and the system calls.
struct JointLawEntry {
  std::string name, help;
  bool breaks = false;
  const void* parametersType = nullptr;                               // &kTypeTag<its Parameters>
  std::shared_ptr<void> (*defaults)() = nullptr;                      // a Parameters with its defaults
  void (*visit)(void* parameters, ParameterVisitor&) = nullptr;
  std::string (*check)(const void* parameters) = nullptr;
  std::shared_ptr<const void> (*material)(const JointMaterial&, const void* parameters) = nullptr;
  JointLawKernel forces = nullptr;
  JointLawEnergy storedEnergy = nullptr;
  JointStrength (*strength)(const void* material) = nullptr;          // nullptr: a law that never breaks
  JointLawOffsets insertionOffsets = nullptr;                         // nullptr: inserted ends start at zero
};

namespace detail {
template <class Law, class = void>
struct HasInsertionOffsets : std::false_type {};
template <class Law>
struct HasInsertionOffsets<Law, std::void_t<decltype(&Law::InsertionOffsets)>> : std::true_type {};
template <class Law, class = void>
struct HasStrength : std::false_type {};
template <class Law>
struct HasStrength<Law, std::void_t<decltype(&Law::Strength)>> : std::true_type {};
}  // namespace detail

// The entry of a law struct (see the top of this file).
template <class Law>
JointLawEntry JointLawEntryFor() {
  using P = typename Law::Parameters;
  using M = typename Law::Material;
  JointLawEntry e;
  e.name = Law::kName, e.help = Law::kHelp, e.breaks = Law::kBreaks, e.parametersType = &kTypeTag<P>;
  e.defaults = []() -> std::shared_ptr<void> { return std::make_shared<P>(); };
  e.visit = [](void* p, ParameterVisitor& v) { static_cast<P*>(p)->visit(v); };
  e.check = [](const void* p) { return Law::Check(*static_cast<const P*>(p)); };
  e.material = [](const JointMaterial& shared, const void* p) -> std::shared_ptr<const void> {
    return std::make_shared<const M>(Law::MakeMaterial(shared, *static_cast<const P*>(p)));
  };
  e.forces = [](std::size_t begin, std::size_t end, const Joint* joints, const void* m, JointState& state,
                const double* x, double* f, double time) {
    return Law::Forces(begin, end, joints, *static_cast<const M*>(m), state, x, f, time);
  };
  e.storedEnergy = [](std::size_t begin, std::size_t end, const Joint* joints, const void* m, const JointState& state,
                      const double* x) { return Law::StoredEnergy(begin, end, joints, *static_cast<const M*>(m), state, x); };
  if constexpr (detail::HasStrength<Law>::value)
    e.strength = [](const void* m) { return Law::Strength(*static_cast<const M*>(m)); };
  if constexpr (detail::HasInsertionOffsets<Law>::value)
    e.insertionOffsets = [](const void* m, double h, double sigma, double tau, double& d0, double& s0) {
      return Law::InsertionOffsets(*static_cast<const M*>(m), h, sigma, tau, d0, s0);
    };
  return e;
}

// The registry: the built-in laws (joint_laws.cpp, one line each) and those registered since. A
// deque, so that the entries FindJointLaw hands out stay where they are when a law is added.
const std::deque<JointLawEntry>& JointLawRegistry();

// Registers (or replaces) a law. Not thread-safe: register at start-up, as with PETSc's
// XXXRegister; replacing a law that a system already uses is not allowed (its material was built
// by the old entry).
void RegisterJointLaw(const JointLawEntry& entry);
template <class Law>
void RegisterJointLaw() {
  RegisterJointLaw(JointLawEntryFor<Law>());
}

const JointLawEntry* FindJointLaw(const std::string& name);  // nullptr for an unknown name
bool JointLawBreaks(const std::string& name);                 // false for an unknown name
std::vector<std::string> JointLawNames();

// The law a run uses: its name and its parameters (nullptr: the law's defaults), with the type
// they are of (JointLawMaterial refuses parameters of another law's type).
struct JointLawChoice {
  std::string name = "elastic";
  std::shared_ptr<const void> parameters;
  const void* parametersType = nullptr;
  template <class Law>
  static JointLawChoice Of(const typename Law::Parameters& p) {
    return {Law::kName, std::make_shared<const typename Law::Parameters>(p), &kTypeTag<typename Law::Parameters>};
  }
};

// The material the choice's kernel reads, built from the joints' shared material (nullptr for an
// unknown law, or parameters of another law's type); strength: its Mohr-Coulomb strength (zero
// for a law that never breaks).
std::shared_ptr<const void> JointLawMaterial(const JointLawChoice& law, const JointMaterial& shared,
                                             JointStrength* strength = nullptr);

}  // namespace breakout::fdem
