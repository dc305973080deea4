// The registry of joint laws (physics/fdem/joint_law.hpp): the built-in laws, one line each.
#include "physics/fdem/joint_law.hpp"
#include "physics/fdem/laws/elastic.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"

namespace breakout::fdem {

namespace {
std::deque<JointLawEntry>& Registry() {
  static std::deque<JointLawEntry> laws{
      JointLawEntryFor<MunjizaMixedLaw>(),
      JointLawEntryFor<ElasticLaw>(),
  };
  return laws;
}
}  // namespace

const std::deque<JointLawEntry>& JointLawRegistry() { return Registry(); }

void RegisterJointLaw(const JointLawEntry& entry) {
  for (auto& l : Registry())
    if (l.name == entry.name) {
      l = entry;
      return;
    }
  Registry().push_back(entry);
}

const JointLawEntry* FindJointLaw(const std::string& name) {
  for (const auto& l : JointLawRegistry())
    if (l.name == name) return &l;
  return nullptr;
}

bool JointLawBreaks(const std::string& name) {
  const JointLawEntry* law = FindJointLaw(name);
  return law && law->breaks;
}

std::vector<std::string> JointLawNames() {
  std::vector<std::string> names;
  for (const auto& l : JointLawRegistry()) names.push_back(l.name);
  return names;
}

std::shared_ptr<const void> JointLawMaterial(const JointLawChoice& law, const JointMaterial& shared,
                                             JointStrength* strength) {
  const JointLawEntry* entry = FindJointLaw(law.name);
  if (!entry || (law.parameters && law.parametersType != entry->parametersType)) return nullptr;
  const std::shared_ptr<void> defaults = law.parameters ? nullptr : entry->defaults();
  auto material = entry->material(shared, law.parameters ? law.parameters.get() : defaults.get());
  if (strength) *strength = entry->strength ? entry->strength(material.get()) : JointStrength{};
  return material;
}

}  // namespace breakout::fdem
