// The joint law "elastic": the intact pre-peak law of joint.hpp (Munjiza's parabola in the
// opening, the tangential penalty in slip), which never softens or breaks. It has no parameters
// of its own: p_n, p_t and f_t are the joints' shared material. A scene with it is the bonded
// continuum of the verification cases (Lame, Kirsch, the poroelastic cylinder).
#pragma once
#include <cstddef>
#include <string>

#include "physics/fdem/joint.hpp"
#include "physics/fdem/joint_law.hpp"

namespace breakout::fdem {

struct ElasticLaw {
  static constexpr const char* kName = "elastic";
  static constexpr const char* kHelp = "elastic never breaks";
  static constexpr bool kBreaks = false;
  struct Parameters {
    void visit(ParameterVisitor&) {}
  };
  static std::string Check(const Parameters&) { return ""; }
  using Material = JointMaterial;
  static Material MakeMaterial(const JointMaterial& shared, const Parameters&) { return shared; }
  static std::size_t Forces(std::size_t begin, std::size_t end, const Joint* joints, const Material& m, JointState&,
                            const double* x, double* f, double) {
    JointForces(begin, end, joints, m, x, f);
    return 0;
  }
  static double StoredEnergy(std::size_t begin, std::size_t end, const Joint* joints, const Material& m,
                             const JointState&, const double* x) {
    return JointStrainEnergy(begin, end, joints, m, x);
  }
};

}  // namespace breakout::fdem
