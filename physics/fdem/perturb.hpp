// Ensemble members of a chaotic run (-fdem_perturb_seed): every free node is displaced at t = 0
// by a random vector no longer than `length`, from a seeded generator.
//
// Why: once joints break, an FDEM run amplifies any difference of its state (a change of the
// rounding moved the 1.5 mm TWC onset by 2.5 %, docs/coupling.md), so one run's onset is one
// draw from a distribution. A comparison of two settings (the re-solve interval) is then a
// comparison of the distributions' means, and those need members that differ by no more than
// the rounding does. A displacement of 1e-9 of the shortest edge strains an element by at most
// about 2e-9: a stress of ~10 Pa against the MPa of the loads, and nothing a joint law can tell
// from its intact state.
//
// The generator is SplitMix64 (Steele, Lea & Flood 2014), written out so that a seed gives the
// same member with every compiler and standard library (std::uniform_real_distribution does not).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace breakout::fdem {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  std::uint64_t state_;
};

// Displaces the nodes of x (2 per node) by vectors uniform in the disc of radius `length`; a
// component for which isConstrained(dof) is true is left where it is. Returns the largest
// displacement applied.
template <class IsConstrained>
double PerturbNodePositions(double* x, std::size_t nodes, std::uint64_t seed, double length,
                            IsConstrained isConstrained) {
  SplitMix64 rng(seed);
  double largest = 0;
  for (std::size_t n = 0; n < nodes; ++n) {
    const double r = length * std::sqrt(rng.uniform()), angle = 2 * M_PI * rng.uniform();
    const double d[2] = {r * std::cos(angle), r * std::sin(angle)};
    double moved = 0;
    for (int k = 0; k < 2; ++k)
      if (!isConstrained(2 * n + k)) x[2 * n + k] += d[k], moved += d[k] * d[k];
    largest = std::fmax(largest, std::sqrt(moved));
  }
  return largest;
}

}  // namespace breakout::fdem
