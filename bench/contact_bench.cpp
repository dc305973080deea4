// Contact micro-benchmark (one core, no PETSc, no gtest) of physics/fdem/contact.hpp on two
// configurations built here:
//   a  a structured block of n x n squares, two triangles each (uniform diagonals), every triangle
//      with its own three nodes (every joint broken), nodes jittered by a uniform +-1e-3 h per
//      component: face neighbours overlap or gap by ~1e-3 h, corner neighbours nearly touch;
//      what a fracture zone of broken joints looks like to the contact.
//   b  a loose random packing: one near-equilateral triangle (side 0.9-1.1 h, random rotation) per
//      site of a square lattice of spacing h, centres jittered by +-0.15 h: a mix of separated
//      pairs and overlaps of up to ~0.15 h.
// Every triangle is a candidate; buffer b = DefaultContactBuffer(h) = 0.2 h; p_c = k_t = 2.35e11 Pa.
// Measures (best of several timed batches):
//   search  ContactSearch::search per triangle from 1e4 to 1e6 triangles, and the log-log slope of
//           the search time against the number of triangles (1 = linear);
//   forces  ContactModel::forces (exact box test, narrow phase both ways, friction, scatter) per
//           candidate pair and per touching pair, with mu = 0 and mu = 0.5. The checksum (sum of
//           |f| after a fixed sequence of calls on a fresh model) lets two builds be compared.
// Build: g++ -std=c++17 -O3 -march=native -DNDEBUG -I/usr/include/eigen3 -I.
//          -Iinclude bench/contact_bench.cpp -o /tmp/cb/contact_bench
// Usage: contact_bench [max_search_triangles]   (default 1e6)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "physics/fdem/contact.hpp"

using namespace breakout::fdem;

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Scene {
  std::vector<double> x;
  std::vector<std::int32_t> conn;
  std::size_t elements() const { return conn.size() / 3; }
  void addTri(const double* p) {  // p: 3 points, made counter-clockwise
    const std::int32_t base = static_cast<std::int32_t>(x.size() / 2);
    const bool ccw = (p[2] - p[0]) * (p[5] - p[1]) - (p[4] - p[0]) * (p[3] - p[1]) > 0;
    const int order[3] = {0, ccw ? 1 : 2, ccw ? 2 : 1};
    for (int k : order) x.push_back(p[2 * k]), x.push_back(p[2 * k + 1]);
    conn.insert(conn.end(), {base, base + 1, base + 2});
  }
};

// (a): n x n squares of side h, diagonal (i,j)-(i+1,j+1), own nodes, jitter +-jit h.
Scene Block(int n, double h, double jit, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-jit * h, jit * h);
  Scene s;
  s.x.reserve(12 * static_cast<std::size_t>(n) * n), s.conn.reserve(6 * static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x0 = h * i, y0 = h * j, x1 = x0 + h, y1 = y0 + h;
      const double t[2][6] = {{x0, y0, x1, y0, x1, y1}, {x0, y0, x1, y1, x0, y1}};
      for (const auto& q : t) {
        double p[6];
        for (int k = 0; k < 6; ++k) p[k] = q[k] + U(rng);
        s.addTri(p);
      }
    }
  return s;
}

// (b): n x n lattice sites of spacing h, one rotated near-equilateral triangle each.
Scene Packing(int n, double h, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Scene s;
  s.x.reserve(6 * static_cast<std::size_t>(n) * n), s.conn.reserve(3 * static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double cx = h * (i + 0.3 * (U(rng) - 0.5)), cy = h * (j + 0.3 * (U(rng) - 0.5));
      const double side = h * (0.9 + 0.2 * U(rng)), r = side / std::sqrt(3.0), th = 2 * M_PI * U(rng);
      double p[6];
      for (int k = 0; k < 3; ++k) {
        const double a = th + 2 * M_PI * k / 3 + 0.1 * (U(rng) - 0.5);
        p[2 * k] = cx + r * std::cos(a), p[2 * k + 1] = cy + r * std::sin(a);
      }
      s.addTri(p);
    }
  return s;
}

// Realisation r of a configuration: (a) jitter seed 7 + r; (b) the same packing, every node moved by
// a further +-1e-3 h (seed r). All realisations of one size share the connectivity and lie within
// the buffer of each other (nodes 2e-3 h apart at most, b/2 = 0.1 h): one pair list serves them all.
Scene Make(char config, int n, double h, unsigned r = 0) {
  if (config == 'a') return Block(n, h, 1e-3, 7 + r);
  Scene s = Packing(n, h, 7);
  std::mt19937_64 rng(100 + r);
  std::uniform_real_distribution<double> U(-1e-3 * h, 1e-3 * h);
  for (double& c : s.x) c += U(rng);
  return s;
}
// Lattice size for about `target` triangles.
int SideFor(char config, double target) {
  return static_cast<int>(std::lround(std::sqrt(config == 'a' ? target / 2 : target)));
}

// Seconds per call of f: batches of at least minBatch seconds, the best of `batches`.
template <class F>
double Time(F&& f, int batches = 7, double minBatch = 0.03) {
  int reps = 1;
  for (;;) {  // calibrate the batch size
    const double t0 = Now();
    for (int r = 0; r < reps; ++r) f();
    if (Now() - t0 >= minBatch || reps >= (1 << 24)) break;
    reps *= 2;
  }
  double best = 1e300;
  for (int b = 0; b < batches; ++b) {
    const double t0 = Now();
    for (int r = 0; r < reps; ++r) f();
    best = std::min(best, (Now() - t0) / reps);
  }
  return best;
}

volatile std::size_t sink = 0;
constexpr int kRealisations = 8;

// Pairs of the list whose exact (uninflated) boxes overlap: what reaches the narrow phase.
std::size_t BoxOverlaps(const std::vector<ContactPair>& P, const Scene& s) {
  std::size_t n = 0;
  for (const auto& p : P) {
    double lo[2][2], hi[2][2];
    const std::int32_t e[2] = {p.a, p.b};
    for (int t = 0; t < 2; ++t)
      for (int d = 0; d < 2; ++d) {
        lo[t][d] = 1e300, hi[t][d] = -1e300;
        for (int q = 0; q < 3; ++q) {
          const double c = s.x[2 * s.conn[3 * e[t] + q] + d];
          lo[t][d] = std::min(lo[t][d], c), hi[t][d] = std::max(hi[t][d], c);
        }
      }
    n += !(hi[0][0] < lo[1][0] || hi[1][0] < lo[0][0] || hi[0][1] < lo[1][1] || hi[1][1] < lo[0][1]);
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  const double maxTri = argc > 1 ? std::atof(argv[1]) : 1e6;
  const double h = 2e-3;  // element size [m]
  const double buffer = DefaultContactBuffer(h);
  ContactParameters par;
  par.penalty = 2.35e11;  // the report's p_n

  std::printf("# contact_bench: h = %g m, buffer = %g h, p_c = %g Pa, k_t = p_c; times are the best of 7 batches\n", h,
              buffer / h, par.penalty);
  std::printf("# broad phase: ContactSearch::search, every triangle a candidate\n");
  std::printf("table,config,triangles,pairs,pairs_per_triangle,search_ms,ns_per_triangle\n");
  const double targets[] = {1e4, 3e4, 1e5, 3e5, 1e6};
  double slope[2] = {0, 0};
  for (int c = 0; c < 2; ++c) {
    const char config = "ab"[c];
    std::vector<double> lx, ly;
    for (double target : targets) {
      if (target > maxTri * 1.01) break;
      const Scene s = Make(config, SideFor(config, target), h);
      const std::size_t ne = s.elements();
      std::vector<std::int32_t> cand(ne);
      for (std::size_t e = 0; e < ne; ++e) cand[e] = static_cast<std::int32_t>(e);
      ContactSearch search(buffer);
      const double t = Time([&] { search.search(cand.data(), ne, s.conn.data(), s.x.data()); }, ne > 400000 ? 3 : 7,
                            0.05);
      const std::size_t np = search.pairs().size();
      std::printf("search,%c,%zu,%zu,%.3f,%.3f,%.2f\n", config, ne, np, double(np) / ne, 1e3 * t, 1e9 * t / ne);
      lx.push_back(std::log(double(ne))), ly.push_back(std::log(t));
    }
    if (lx.size() >= 2) {  // least-squares slope of log t against log n
      double mx = 0, my = 0, sxx = 0, sxy = 0;
      for (std::size_t k = 0; k < lx.size(); ++k) mx += lx[k], my += ly[k];
      mx /= lx.size(), my /= lx.size();
      for (std::size_t k = 0; k < lx.size(); ++k) sxx += (lx[k] - mx) * (lx[k] - mx), sxy += (lx[k] - mx) * (ly[k] - my);
      slope[c] = sxy / sxx;
    }
  }
  std::printf("# log-log slope of the search time against triangles (1 = linear, per-triangle cost ~ n^(slope-1)): "
              "a %.3f, b %.3f\n",
              slope[0], slope[1]);

  std::printf("# narrow phase + forces: ContactModel::forces on the searched list (450 triangles: the fracture run's "
              "size). positions: fixed = the same every call (a short list's branch outcomes can be learnt by\n"
              "# the predictor); moving = cycling through %d realisations of the jitter, nodes ~1e-3 h apart (a run's "
              "v dt); box_overlaps and touching of moving: the mean over the realisations\n",
              kRealisations);
  std::printf(
      "table,config,triangles,mu,positions,pairs,box_overlaps,touching,us_per_call,ns_per_pair,ns_per_touching,checksum\n");
  const double sizes[] = {450, 1e4, 1e5};
  for (int c = 0; c < 2; ++c) {
    const char config = "ab"[c];
    for (double target : sizes) {
      const int side = SideFor(config, target);
      std::vector<Scene> real;
      for (int r = 0; r < kRealisations; ++r) real.push_back(Make(config, side, h, r));
      const Scene& s = real[0];
      const std::size_t ne = s.elements(), nn = s.x.size() / 2;
      std::vector<std::int32_t> cand(ne);
      for (std::size_t e = 0; e < ne; ++e) cand[e] = static_cast<std::int32_t>(e);
      // Half-step velocities ~ 0.05 m/s, dt = 1e-7 s: a slip of ~ 2.5e-6 h per call.
      std::mt19937_64 rng(3);
      std::uniform_real_distribution<double> U(-0.05, 0.05);
      std::vector<double> v(2 * nn), f(2 * nn, 0.0);
      for (double& q : v) q = U(rng);
      const double dt = 1e-7;
      for (double mu : {0.0, 0.5}) {
        ContactParameters p = par;
        p.friction = mu;
        // Checksum on a fresh model: three calls on realisation 0 (stick, then the springs load).
        double checksum = 0;
        std::fill(f.begin(), f.end(), 0.0);
        {
          ContactModel cm(p, buffer);
          cm.update(cand.data(), ne, s.conn.data(), s.x.data(), nullptr, nullptr, true);
          for (int k = 0; k < 3; ++k) cm.forces(s.conn.data(), s.x.data(), v.data(), k ? dt : 0.0, f.data());
          for (double q : f) checksum += std::fabs(q);
          std::fill(f.begin(), f.end(), 0.0);
        }
        ContactModel cm(p, buffer);
        cm.update(cand.data(), ne, s.conn.data(), s.x.data(), nullptr, nullptr, true);
        const std::size_t np = cm.pairs().size();
        double nbox = 0, touching = 0;  // over the realisations
        for (const Scene& q : real) {
          nbox += BoxOverlaps(cm.pairs(), q);
          touching += cm.forces(q.conn.data(), q.x.data(), v.data(), dt, f.data()).touching;
        }
        const double nbox0 = BoxOverlaps(cm.pairs(), s);
        const double touching0 = cm.forces(s.conn.data(), s.x.data(), v.data(), dt, f.data()).touching;
        nbox /= kRealisations, touching /= kRealisations;
        const double tFixed =
            Time([&] { sink = sink + cm.forces(s.conn.data(), s.x.data(), v.data(), dt, f.data()).touching; });
        std::size_t call = 0;
        const double tMoving = Time([&] {
          const Scene& q = real[call++ % kRealisations];
          sink = sink + cm.forces(q.conn.data(), q.x.data(), v.data(), dt, f.data()).touching;
        });
        for (int mode = 0; mode < 2; ++mode) {
          const double t = mode ? tMoving : tFixed, nb = mode ? nbox : nbox0, nt = mode ? touching : touching0;
          std::printf("forces,%c,%zu,%.1f,%s,%zu,%.0f,%.0f,%.2f,%.2f,%.2f,%.12e\n", config, ne, mu, mode ? "moving" : "fixed",
                      np, nb, nt, 1e6 * t, 1e9 * t / np, 1e9 * t / std::max(nt, 1.0), checksum);
        }
      }
    }
  }
  return 0;
}
