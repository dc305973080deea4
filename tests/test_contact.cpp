// Unit and verification tests of contact between triangles (physics/fdem/contact.hpp;
// docs/design.md "Contact", Munjiza 2004 ch. 2): the grid broad phase against brute force and its
// search rule, the potential force against hand integrations of phi, its energy against the
// force, the stiffness bound of the time step, the friction spring and its history, and three
// small explicit dynamics: a block sliding and a block sticking on an inclined plane, and an
// elastic impact.
// No PETSc is needed (the project's test main initialises it anyway).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <array>
#include <set>
#include <vector>

#include "physics/fdem/contact.hpp"
#include "physics/fdem/cst.hpp"
#include "physics/fdem/explicit.hpp"

using namespace breakout::fdem;

namespace {

// ------------------------------------------------------------------ broad phase helpers

struct Soup {
  std::vector<double> x;
  std::vector<std::int32_t> conn;
  int addNode(double px, double py) {
    x.push_back(px), x.push_back(py);
    return static_cast<int>(x.size() / 2 - 1);
  }
  void addTri(int a, int b, int c) {
    const double A2 = (x[2 * b] - x[2 * a]) * (x[2 * c + 1] - x[2 * a + 1]) - (x[2 * c] - x[2 * a]) * (x[2 * b + 1] - x[2 * a + 1]);
    if (A2 > 0) conn.insert(conn.end(), {a, b, c});
    else conn.insert(conn.end(), {a, c, b});
  }
  std::size_t elements() const { return conn.size() / 3; }
};

// n random triangles of size in [smin, smax] in the unit square; every 4th shares a node with the
// one before (a continuum piece: such pairs must be excluded); `far` of them far away (coarsening).
Soup RandomSoup(int n, unsigned seed, double smin, double smax, int far = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Soup s;
  for (int e = 0; e < n; ++e) {
    const double size = smin + (smax - smin) * U(rng);
    double cx = U(rng), cy = U(rng);
    if (e < far) cx = 1e3 * U(rng), cy = -1e3 * U(rng);
    int a;
    if (e % 4 == 1) {
      a = s.conn[3 * (e - 1)];
      cx = s.x[2 * a], cy = s.x[2 * a + 1];
    } else {
      a = s.addNode(cx + size * (U(rng) - 0.5), cy + size * (U(rng) - 0.5));
    }
    const int b = s.addNode(cx + size * (U(rng) - 0.5), cy + size * (U(rng) - 0.5));
    const int c = s.addNode(cx + size * (U(rng) - 0.5), cy + size * (U(rng) - 0.5));
    s.addTri(a, b, c);
  }
  return s;
}

bool ExcludeSome(std::int32_t a, std::int32_t b, const void*) { return (7 * a + b) % 11 == 0; }

// The O(n^2) reference: every pair of candidates whose boxes inflated by hb overlap, with the same
// exclusions (same floating-point expressions as the grid search, so the sets must be equal).
std::set<std::pair<int, int>> BruteForce(const Soup& s, const std::vector<std::int32_t>& cand, double hb,
                                         ContactExcludedFn excluded) {
  std::vector<double> box(4 * cand.size());
  for (std::size_t k = 0; k < cand.size(); ++k) {
    const std::int32_t* nd = &s.conn[3 * cand[k]];
    double xl = 1e300, xh = -1e300, yl = 1e300, yh = -1e300;
    for (int q = 0; q < 3; ++q) {
      xl = std::min(xl, s.x[2 * nd[q]]), xh = std::max(xh, s.x[2 * nd[q]]);
      yl = std::min(yl, s.x[2 * nd[q] + 1]), yh = std::max(yh, s.x[2 * nd[q] + 1]);
    }
    box[4 * k] = xl - hb, box[4 * k + 1] = xh + hb, box[4 * k + 2] = yl - hb, box[4 * k + 3] = yh + hb;
  }
  std::set<std::pair<int, int>> out;
  for (std::size_t i = 0; i < cand.size(); ++i)
    for (std::size_t j = i + 1; j < cand.size(); ++j) {
      const double* p = &box[4 * i];
      const double* q = &box[4 * j];
      if (p[0] > q[1] || q[0] > p[1] || p[2] > q[3] || q[2] > p[3]) continue;
      bool share = false;
      for (int u = 0; u < 3; ++u)
        for (int w = 0; w < 3; ++w) share |= s.conn[3 * cand[i] + u] == s.conn[3 * cand[j] + w];
      if (share) continue;
      const int a = std::min(cand[i], cand[j]), b = std::max(cand[i], cand[j]);
      if (excluded && excluded(a, b, nullptr)) continue;
      out.insert({a, b});
    }
  return out;
}

// ------------------------------------------------------------------ narrow phase helpers

// Rotates by alpha about the origin and translates.
void Place(double* p, int n, double alpha, double tx, double ty) {
  const double c = std::cos(alpha), s = std::sin(alpha);
  for (int k = 0; k < n; ++k) {
    const double x = p[2 * k], y = p[2 * k + 1];
    p[2 * k] = c * x - s * y + tx, p[2 * k + 1] = s * x + c * y + ty;
  }
}

struct PairCheck {
  double F[2];         // total force on a
  double sum, moment;  // |sum of the six nodal forces| / |F|, |moment| / (|F| * size)
};

PairCheck CheckPair(const double* a, const double* b, double pc, double size) {
  double fa[6] = {}, fb[6] = {};
  EXPECT_TRUE(ContactPairForces(a, b, pc, fa, fb));
  PairCheck r{};
  r.F[0] = fa[0] + fa[2] + fa[4], r.F[1] = fa[1] + fa[3] + fa[5];
  const double Fm = std::hypot(r.F[0], r.F[1]);
  double sx = 0, sy = 0, M = 0;
  for (int q = 0; q < 3; ++q) {
    sx += fa[2 * q] + fb[2 * q], sy += fa[2 * q + 1] + fb[2 * q + 1];
    M += a[2 * q] * fa[2 * q + 1] - a[2 * q + 1] * fa[2 * q] + b[2 * q] * fb[2 * q + 1] - b[2 * q + 1] * fb[2 * q];
  }
  r.sum = std::hypot(sx, sy) / Fm;
  r.moment = std::fabs(M) / (Fm * size);
  return r;
}


// Independent reference for the resultant: the area form of Munjiza's force, on A
//   F_A = -p \int_{A∩B} grad phi_B dA + p \int_{A∩B} grad phi_A dA,
// grad phi constant on each sub-triangle; A∩(sub-triangle) by clipping with lines in x, y.
using Poly = std::vector<std::array<double, 2>>;
Poly ClipLeft(const Poly& P, const double* p, const double* q) {  // keep the left of p -> q
  auto side = [&](const std::array<double, 2>& r) { return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]); };
  Poly out;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const auto& A = P[k];
    const auto& B = P[(k + 1) % P.size()];
    const double sa = side(A), sb = side(B);
    if (sa >= 0) out.push_back(A);
    if ((sa >= 0) != (sb >= 0)) {
      const double t = sa / (sa - sb);
      out.push_back({A[0] + t * (B[0] - A[0]), A[1] + t * (B[1] - A[1])});
    }
  }
  return out;
}
double PolyArea(const Poly& P) {
  double s = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const auto& A = P[k];
    const auto& B = P[(k + 1) % P.size()];
    s += A[0] * B[1] - B[0] * A[1];
  }
  return 0.5 * s;
}
// \int_{c ∩ t} grad phi_t dA.
void AreaIntegralOfGradPhi(const double* c, const double* t, double* out) {
  out[0] = out[1] = 0;
  const double cx = (t[0] + t[2] + t[4]) / 3, cy = (t[1] + t[3] + t[5]) / 3, A2 = contact_detail::TwiceArea(t);
  for (int e = 0; e < 3; ++e) {  // sub-triangle (centroid, edge e: t_e -> t_{e+1})
    const int f = (e + 1) % 3;
    const double C[2] = {cx, cy}, P[2] = {t[2 * e], t[2 * e + 1]}, Q[2] = {t[2 * f], t[2 * f + 1]};
    Poly poly = {{c[0], c[1]}, {c[2], c[3]}, {c[4], c[5]}};
    poly = ClipLeft(poly, P, Q);
    if (poly.size() >= 3) poly = ClipLeft(poly, Q, C);
    if (poly.size() >= 3) poly = ClipLeft(poly, C, P);
    if (poly.size() < 3) continue;
    // phi = 3 (distance to the edge) / altitude: grad = 3 (inward unit normal) / (A2 / L).
    const double gx = -3.0 * (Q[1] - P[1]) / A2, gy = 3.0 * (Q[0] - P[0]) / A2;  // 3 (-dy, dx) L / (L A2)
    const double area = PolyArea(poly);
    out[0] += area * gx, out[1] += area * gy;
  }
}

// ------------------------------------------------------------------ dynamics harness

// Rock of report Table 3.2.3.1 (E 4.7 GPa, nu 0.26, plane strain), as analytic::Elastic has it
// (not included here: its header pulls in PETSc).
struct Elastic {
  double E = 4.7e9, nu = 0.26;
  double G() const { return E / (2.0 * (1.0 + nu)); }
  double lambda() const { return 2.0 * G() * nu / (1.0 - 2.0 * nu); }
  double M() const { return lambda() + 2.0 * G(); }
};
CstMaterial Rock(const Elastic& e) { return {e.G(), e.lambda(), 0.0}; }

// Bodies of structured triangles (alternating diagonals), lumped masses, CST forces, contact,
// gravity and a velocity-Verlet (central-difference) loop with full-step velocities for energy.
struct Scene {
  std::vector<double> x, v, f, m;
  std::vector<std::int32_t> conn, body;  // body: per element
  std::vector<int> nodeBody;
  std::vector<std::uint8_t> fixed;       // per node
  std::vector<CstReference> ref;
  std::vector<std::int32_t> cand;
  CstMaterial mat;
  double rho = 2580, gx = 0, gy = 0;
  ContactModel contact;

  // Rectangle [0,Lx] x [0,Ly] in local coordinates (xi, eta), mapped to x = o + xi t + eta n.
  int addRect(double Lx, double Ly, int nx, int ny, double ox, double oy, double tx = 1, double ty = 0) {
    const int id = nodeBody.empty() ? 0 : *std::max_element(nodeBody.begin(), nodeBody.end()) + 1;
    const int base = static_cast<int>(x.size() / 2);
    const double nxv = -ty, nyv = tx;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const double xi = Lx * i / nx, eta = Ly * j / ny;
        x.push_back(ox + xi * tx + eta * nxv), x.push_back(oy + xi * ty + eta * nyv);
        nodeBody.push_back(id);
      }
    auto nid = [&](int i, int j) { return base + j * (nx + 1) + i; };
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = nid(i, j), b = nid(i + 1, j), c = nid(i + 1, j + 1), d = nid(i, j + 1);
        if ((i + j) % 2) conn.insert(conn.end(), {a, b, c, a, c, d});
        else conn.insert(conn.end(), {a, b, d, b, c, d});
        body.push_back(id), body.push_back(id);
      }
    return id;
  }
  void finish(const CstMaterial& material, double density) {
    mat = material, rho = density;
    const std::size_t nn = x.size() / 2, ne = conn.size() / 3;
    v.assign(2 * nn, 0.0), f.assign(2 * nn, 0.0), m.assign(nn, 0.0), fixed.resize(nn, 0);
    ref.resize(ne);
    for (std::size_t e = 0; e < ne; ++e)
      ASSERT_TRUE(MakeReference(&x[2 * conn[3 * e]], &x[2 * conn[3 * e + 1]], &x[2 * conn[3 * e + 2]], ref[e]));
    CstLumpedMass(ne, conn.data(), ref.data(), rho, m.data());
    cand.resize(ne);
    for (std::size_t e = 0; e < ne; ++e) cand[e] = static_cast<std::int32_t>(e);
  }
  static bool SameBody(std::int32_t a, std::int32_t b, const void* ctx) {
    const auto* bd = static_cast<const std::vector<std::int32_t>*>(ctx);
    return (*bd)[a] == (*bd)[b];
  }
  ContactStep computeForces(double dt, bool energy) {
    std::fill(f.begin(), f.end(), 0.0);
    std::size_t bad = 0;
    EXPECT_TRUE(CstForces(0, ref.size(), conn.data(), ref.data(), mat, x.data(), v.data(), f.data(), &bad));
    contact.update(cand.data(), cand.size(), conn.data(), x.data(), SameBody, &body);
    const ContactStep st = contact.forces(conn.data(), x.data(), v.data(), dt, f.data(), energy);
    for (std::size_t n = 0; n < m.size(); ++n) f[2 * n] += m[n] * gx, f[2 * n + 1] += m[n] * gy;
    return st;
  }
  // Stable step: the elements' (power iteration, explicit.hpp) combined with the contact bound.
  double stableStep() {
    ExplicitContinuum el;
    EXPECT_EQ(el.init(x, conn, mat, rho), "");
    for (std::size_t n = 0; n < fixed.size(); ++n)
      if (fixed[n]) el.fix(n, 0), el.fix(n, 1);
    const double dtEl = el.criticalTimeStep(300);
    double Lmax = 0, amin = 1e300, mmin = 1e300;
    for (std::size_t e = 0; e < conn.size() / 3; ++e) {
      const double* p[3] = {&x[2 * conn[3 * e]], &x[2 * conn[3 * e + 1]], &x[2 * conn[3 * e + 2]]};
      const double A2 = 2 * ref[e].area0;
      for (int q = 0; q < 3; ++q) {
        const double L = std::hypot(p[(q + 1) % 3][0] - p[q][0], p[(q + 1) % 3][1] - p[q][1]);
        Lmax = std::max(Lmax, L), amin = std::min(amin, A2 / L);
      }
    }
    for (std::size_t n = 0; n < m.size(); ++n)
      if (!fixed[n]) mmin = std::min(mmin, m[n]);
    return CriticalTimeStepWithContact(dtEl, ContactNodeStiffness(contact.parameters(), Lmax, amin), mmin);
  }
  double kinetic() const {
    double K = 0;
    for (std::size_t i = 0; i < v.size(); ++i) K += 0.5 * m[i / 2] * v[i] * v[i];
    return K;
  }
  // Centre of mass and its velocity of one body.
  void com(int id, double* c, double* u) const {
    double M = 0;
    c[0] = c[1] = u[0] = u[1] = 0;
    for (std::size_t n = 0; n < m.size(); ++n)
      if (nodeBody[n] == id) {
        M += m[n];
        c[0] += m[n] * x[2 * n], c[1] += m[n] * x[2 * n + 1], u[0] += m[n] * v[2 * n], u[1] += m[n] * v[2 * n + 1];
      }
    c[0] /= M, c[1] /= M, u[0] /= M, u[1] /= M;
  }
  // One velocity-Verlet step (the central-difference scheme with full-step velocities). extra(v, f)
  // may add forces or constrain velocities (settling).
  template <class Extra>
  ContactStep step(double dt, bool energy, Extra extra) {
    const std::size_t nn = m.size();
    for (std::size_t n = 0; n < nn; ++n)
      if (!fixed[n]) v[2 * n] += 0.5 * dt * f[2 * n] / m[n], v[2 * n + 1] += 0.5 * dt * f[2 * n + 1] / m[n];
    extra(true);
    for (std::size_t n = 0; n < nn; ++n)
      if (!fixed[n]) x[2 * n] += dt * v[2 * n], x[2 * n + 1] += dt * v[2 * n + 1];
    const ContactStep st = computeForces(dt, energy);  // v dt = x_{n+1} - x_n: the friction slip
    extra(false);
    for (std::size_t n = 0; n < nn; ++n)
      if (!fixed[n]) v[2 * n] += 0.5 * dt * f[2 * n] / m[n], v[2 * n + 1] += 0.5 * dt * f[2 * n + 1] / m[n];
    extra(true);
    return st;
  }
};

}  // namespace

// ================================================================== broad phase

// The grid finds exactly the pairs an O(n^2) box test finds (inflated boxes, shared nodes and the
// caller's predicate excluded), sorted and without duplicates; a thinly spread set (coarsened
// grid) and a graded set of sizes included.
TEST(ContactSearch, FindsEveryPairOfTheBruteForceBoxTest) {
  struct Case {
    unsigned seed;
    int n;
    double smin, smax;
    int far;
  };
  const Case cases[] = {{1, 3000, 0.01, 0.03, 0}, {2, 3000, 0.01, 0.03, 0}, {3, 2500, 0.002, 0.06, 0},
                        {4, 3000, 0.01, 0.03, 40}, {5, 2000, 0.02, 0.02, 0}};
  for (const Case& c : cases) {
    Soup s = RandomSoup(c.n, c.seed, c.smin, c.smax, c.far);
    std::mt19937 rng(100 + c.seed);
    std::vector<std::int32_t> cand;
    for (std::size_t e = 0; e < s.elements(); ++e)
      if (rng() % 5) cand.push_back(static_cast<std::int32_t>(e));  // a subset, in shuffled order
    std::shuffle(cand.begin(), cand.end(), rng);
    const double buffer = 0.2 * 0.5 * (c.smin + c.smax);
    ContactSearch search(buffer);
    for (int pass = 0; pass < 2; ++pass) {  // twice: the reused buffers give the same answer
      search.search(cand.data(), cand.size(), s.conn.data(), s.x.data(), pass ? ExcludeSome : nullptr, nullptr);
      const auto ref = BruteForce(s, cand, 0.5 * buffer, pass ? ExcludeSome : nullptr);
      const auto& P = search.pairs();
      for (std::size_t k = 0; k < P.size(); ++k) {
        EXPECT_LT(P[k].a, P[k].b);
        if (k) {
          EXPECT_TRUE(P[k - 1] < P[k]) << "not sorted or duplicated at " << k;
        }
      }
      std::set<std::pair<int, int>> got;
      for (const auto& p : P) got.insert({p.a, p.b});
      EXPECT_EQ(got.size(), P.size()) << "duplicates";
      EXPECT_TRUE(got == ref) << "seed " << c.seed << ": grid " << got.size() << " pairs, brute force " << ref.size();
      EXPECT_GT(ref.size(), 100u);
    }
  }
}

// Exclusions that change only for some elements (joints that broke): readmit asks the predicate
// again for the excluded pairs with a marked element, and the list becomes exactly what a search
// at the same positions with the new predicate gives; pairs of unmarked elements stay excluded,
// and the friction history of the pairs already listed moves with them (ContactModel::readmit).
std::set<int> gFreed;  // elements whose exclusions are lifted
bool ExcludeSomeUnlessFreed(std::int32_t a, std::int32_t b, const void*) {
  return ExcludeSome(a, b, nullptr) && !gFreed.count(a) && !gFreed.count(b);
}
TEST(ContactSearch, ReadmitGivesTheListOfASearchWithTheNewExclusions) {
  Soup s = RandomSoup(3000, 11, 0.01, 0.03);
  std::vector<std::int32_t> cand(s.elements());
  for (std::size_t e = 0; e < cand.size(); ++e) cand[e] = static_cast<std::int32_t>(e);
  const double buffer = 0.004;
  gFreed.clear();
  ContactSearch search(buffer);
  search.search(cand.data(), cand.size(), s.conn.data(), s.x.data(), ExcludeSomeUnlessFreed, nullptr);
  const std::size_t before = search.pairs().size();
  // Lift the exclusions of every 7th element, but mark only half of those: the other half stays out.
  std::vector<std::uint8_t> marked(s.elements(), 0);
  std::set<int> freedMarked;
  for (int e = 0; e < static_cast<int>(s.elements()); e += 7) {
    gFreed.insert(e);
    if (e % 14 == 0) marked[e] = 1, freedMarked.insert(e);
  }
  std::vector<std::uint8_t> isNew;
  const std::size_t added = search.readmit(marked.data(), ExcludeSomeUnlessFreed, nullptr, isNew);
  EXPECT_GT(added, 10u);
  EXPECT_EQ(search.pairs().size(), before + added);
  ASSERT_EQ(isNew.size(), search.pairs().size());
  // The reference: a search at the same positions where only the marked elements are freed.
  gFreed = freedMarked;
  const auto ref = BruteForce(s, cand, 0.5 * buffer, ExcludeSomeUnlessFreed);
  std::set<std::pair<int, int>> got;
  std::size_t fresh = 0;
  for (std::size_t k = 0; k < search.pairs().size(); ++k) {
    const auto& p = search.pairs()[k];
    got.insert({p.a, p.b});
    fresh += isNew[k];
    if (isNew[k]) {
      EXPECT_TRUE(ExcludeSome(p.a, p.b, nullptr) && (marked[p.a] || marked[p.b])) << p.a << " " << p.b;
    }
    if (k) {
      ASSERT_TRUE(search.pairs()[k - 1] < p);
    }
  }
  EXPECT_EQ(fresh, added);
  EXPECT_TRUE(got == ref) << got.size() << " vs " << ref.size();
  // Asked again with nothing marked: nothing joins.
  std::fill(marked.begin(), marked.end(), 0);
  EXPECT_EQ(search.readmit(marked.data(), ExcludeSomeUnlessFreed, nullptr, isNew), 0u);
  gFreed.clear();
}

// A large list goes through the counting sort by element (>= 4096 pairs; the candidates in
// reversed order, so the scatter runs against the sweep): still sorted, equal to brute force.
TEST(ContactSearch, CountingSortedListOfAManyPairSearch) {
  Soup s = RandomSoup(6000, 9, 0.02, 0.05);
  std::vector<std::int32_t> cand(s.elements());
  for (std::size_t e = 0; e < cand.size(); ++e) cand[e] = static_cast<std::int32_t>(cand.size() - 1 - e);
  ContactSearch search(0.01);
  search.search(cand.data(), cand.size(), s.conn.data(), s.x.data());
  const auto ref = BruteForce(s, cand, 0.005, nullptr);
  ASSERT_GE(search.pairs().size(), 16384u);
  std::set<std::pair<int, int>> got;
  for (std::size_t k = 0; k < search.pairs().size(); ++k) {
    got.insert({search.pairs()[k].a, search.pairs()[k].b});
    if (k) {
      ASSERT_TRUE(search.pairs()[k - 1] < search.pairs()[k]);
    }
  }
  EXPECT_TRUE(got == ref) << got.size() << " vs " << ref.size();
}

// ContactModel::forces clips the edges of 128-pair chunks together, in vector lanes, and applies
// them pair by pair afterwards: its forces must be, bit for bit, those of PairForces called pair
// by pair in the list's order and scattered in that order (the same operations in the same
// order; -ffp-contract=off). A random soup with many overlaps (far more than one chunk of
// overlapping pairs) and a few degenerate triangles (zero area: contactors only).
TEST(ContactForce, ChunkedNarrowPhaseEqualsPairByPairBitForBit) {
  Soup s = RandomSoup(800, 21, 0.03, 0.08);
  for (int d = 0; d < 6; ++d) {  // collinear nodes: twice the area is 0
    const double cx = 0.1 + 0.15 * d, cy = 0.5;
    const int a = s.addNode(cx, cy), b = s.addNode(cx + 0.04, cy + 0.01), c = s.addNode(cx + 0.08, cy + 0.02);
    s.conn.insert(s.conn.end(), {a, b, c});
  }
  std::vector<std::int32_t> cand(s.elements());
  for (std::size_t e = 0; e < cand.size(); ++e) cand[e] = static_cast<std::int32_t>(e);
  const double pc = 2.35e11;
  ContactModel model(ContactParameters{pc, 0.0, 0.0}, 0.01);
  model.update(cand.data(), cand.size(), s.conn.data(), s.x.data(), nullptr, nullptr, true);
  std::vector<double> f(s.x.size(), 0.0), fref(s.x.size(), 0.0), v(s.x.size(), 0.0);
  const ContactStep st = model.forces(s.conn.data(), s.x.data(), v.data(), 0.0, f.data());
  std::size_t touching = 0, degenerateTouching = 0;
  for (const ContactPair& P : model.pairs()) {
    double a[6], b[6], fa[6] = {0, 0, 0, 0, 0, 0}, fb[6] = {0, 0, 0, 0, 0, 0};
    const std::int32_t* na = &s.conn[3 * P.a];
    const std::int32_t* nb = &s.conn[3 * P.b];
    for (int q = 0; q < 3; ++q) {
      a[2 * q] = s.x[2 * na[q]], a[2 * q + 1] = s.x[2 * na[q] + 1];
      b[2 * q] = s.x[2 * nb[q]], b[2 * q + 1] = s.x[2 * nb[q] + 1];
    }
    const double A2a = contact_detail::TwiceArea(a), A2b = contact_detail::TwiceArea(b);
    std::uint8_t axis = 6;
    if (!contact_detail::PairForces(a, b, A2a, A2b, A2a > 0 ? 1.0 / A2a : 0.0, A2b > 0 ? 1.0 / A2b : 0.0, pc, fa, fb,
                                    nullptr, axis))
      continue;
    ++touching, degenerateTouching += !(A2a > 0) || !(A2b > 0);
    for (int q = 0; q < 3; ++q) {
      fref[2 * na[q]] += fa[2 * q], fref[2 * na[q] + 1] += fa[2 * q + 1];
      fref[2 * nb[q]] += fb[2 * q], fref[2 * nb[q] + 1] += fb[2 * q + 1];
    }
  }
  ASSERT_GT(touching, 3 * 128u) << "several chunks of overlapping pairs";
  EXPECT_GT(degenerateTouching, 0u) << "a degenerate triangle overlaps something";
  EXPECT_EQ(st.touching, touching);
  std::size_t nonzero = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_EQ(f[i], fref[i]) << "component " << i;  // exact: the same bits
    nonzero += f[i] != 0;
  }
  EXPECT_GT(nonzero, f.size() / 4);
}

// The search rule: after every node moved by less than b/2 per component, the old list still holds
// every pair whose exact (uninflated) boxes overlap, and needsSearch says no; one node moved by
// more than b/2 makes it say yes.
TEST(ContactSearch, ListStaysCompleteUntilANodeMovesHalfTheBuffer) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    Soup s = RandomSoup(3000, 20 + seed, 0.01, 0.03);
    std::vector<std::int32_t> cand(s.elements());
    for (std::size_t e = 0; e < cand.size(); ++e) cand[e] = static_cast<std::int32_t>(e);
    const double b = 0.004;
    ContactSearch search(b);
    search.search(cand.data(), cand.size(), s.conn.data(), s.x.data());
    std::set<std::pair<int, int>> listed;
    for (const auto& p : search.pairs()) listed.insert({p.a, p.b});
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-0.499 * b, 0.499 * b);
    Soup moved = s;
    for (double& c : moved.x) c += U(rng);
    EXPECT_FALSE(search.needsSearch(moved.x.data()));
    EXPECT_LT(search.maxDisplacement(moved.x.data()), 0.5 * b);
    const auto touching = BruteForce(moved, cand, 0.0, nullptr);
    for (const auto& p : touching) EXPECT_TRUE(listed.count(p)) << "missed " << p.first << "," << p.second;
    moved.x[2 * 17 + 1] = s.x[2 * 17 + 1] + 0.51 * b;
    EXPECT_TRUE(search.needsSearch(moved.x.data()));
  }
}

// ================================================================== narrow phase: hand results

// Vertex of A (apex (0,d), 45-degree sides of half-width s) pushed by d into the edge y = 0 of
// B = (-1,0),(1,0),(0,1) (altitude a_B = 1). A in B: phi_B = 3y/a_B on the small triangle
// of area d^2, force -p \int grad phi_B dA = -3 p d^2 / a_B. B in A: B's edge crosses A's two
// side sub-triangles, phi_A = 3 (distance to the side)/(sqrt2 s), \int phi_A dx = 3 d^2/(2s).
// Total on A: (0, -3 p d^2 (1/a_B + 1/(2s))), rotated with the configuration. The integration is
// exact: the tolerance is round-off (1e-11 relative).
TEST(ContactForce, VertexIntoEdgeMatchesTheIntegralOfPhi) {
  const double p = 4.7e10, s = 0.5;
  for (double d : {0.005, 0.01, 0.02, 0.04})
    for (double alpha : {0.0, 0.7, -2.1}) {
      double a[6] = {0, d, -s, d - s, s, d - s}, b[6] = {-1, 0, 1, 0, 0, 1};
      Place(a, 3, alpha, 0.3, -0.7), Place(b, 3, alpha, 0.3, -0.7);
      const PairCheck r = CheckPair(a, b, p, 2.0);
      const double F = 3 * p * d * d * (1.0 + 1.0 / (2 * s));
      const double ex = F * std::sin(alpha), ey = -F * std::cos(alpha);  // R (0, -F)
      EXPECT_NEAR(r.F[0], ex, 1e-11 * F) << "d " << d << " alpha " << alpha;
      EXPECT_NEAR(r.F[1], ey, 1e-11 * F) << "d " << d << " alpha " << alpha;
      EXPECT_LT(r.sum, 1e-12);
      EXPECT_LT(r.moment, 1e-12);
    }
}

// Flat contact: the top edge (length 1) of A = (-0.5,d),(0,d-1),(0.5,d) at depth d inside
// B = (-1,0),(1,0),(0,1) (both altitudes 1). A in B: -p \int_{A∩B} grad phi_B = -3 p d (1 - d/2);
// B in A: \int phi_A over B's edge = 3d (1 - 3d) + 2 (3d d/2) = 3d - 6d^2. Total on A:
// (0, -p (6d - 7.5 d^2)), normal to the contact edge; W = p (3 d^2 - 2.5 d^3).
TEST(ContactForce, FlatEdgeMatchesTheIntegralOfPhi) {
  const double p = 4.7e10;
  for (double d : {0.002, 0.01, 0.05, 0.1})
    for (double alpha : {0.0, 0.4, 2.5}) {
      double a[6] = {-0.5, d, 0, d - 1, 0.5, d}, b[6] = {-1, 0, 1, 0, 0, 1};
      Place(a, 3, alpha, -1.2, 0.4), Place(b, 3, alpha, -1.2, 0.4);
      const PairCheck r = CheckPair(a, b, p, 2.0);
      const double F = p * (6 * d - 7.5 * d * d);
      EXPECT_NEAR(r.F[0], F * std::sin(alpha), 1e-11 * F) << "d " << d;
      EXPECT_NEAR(r.F[1], -F * std::cos(alpha), 1e-11 * F) << "d " << d;
      EXPECT_LT(r.sum, 1e-12);
      EXPECT_LT(r.moment, 1e-12);
      const double W = p * (3 * d * d - 2.5 * d * d * d);
      EXPECT_NEAR(ContactPairPotential(a, b, p), W, 1e-11 * W) << "d " << d;
    }
  // Apart: no force, no energy.
  double a[6] = {-0.5, -1e-9, 0, -1.000000001, 0.5, -1e-9}, b[6] = {-1, 0, 1, 0, 0, 1};
  double fa[6] = {}, fb[6] = {};
  EXPECT_FALSE(ContactPairForces(a, b, p, fa, fb));
  EXPECT_EQ(ContactPairPotential(a, b, p), 0.0);
}

// The edge integral over the contactor's boundary equals the area form (divergence theorem) for
// generic overlaps, shallow and deep (one triangle inside the other included): to round-off.
TEST(ContactForce, EdgeIntegralEqualsTheAreaIntegralForGenericOverlaps) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double p = 3e9;
  int checked = 0;
  double worst = 0;
  for (int trial = 0; trial < 300; ++trial) {
    double a[6], b[6];
    const double rb = trial % 10 == 0 ? 0.25 : 0.8, off = trial % 10 == 0 ? 0.1 : 1.0;  // some: b inside a
    for (int q = 0; q < 3; ++q) {
      const double ang = 2.0944 * q + 0.5 * U(rng);
      a[2 * q] = std::cos(ang) * (0.8 + 0.2 * U(rng)), a[2 * q + 1] = std::sin(ang) * (0.8 + 0.2 * U(rng));
      const double bng = 2.0944 * q + 0.5 * U(rng) + 3 * U(rng);
      b[2 * q] = off * (1 + 0.3 * U(rng)) + std::cos(bng) * rb, b[2 * q + 1] = 0.4 * U(rng) + std::sin(bng) * rb;
    }
    if (contact_detail::TwiceArea(b) <= 0) std::swap(b[2], b[4]), std::swap(b[3], b[5]);
    double fa[6] = {}, fb[6] = {};
    if (!ContactPairForces(a, b, p, fa, fb)) continue;
    ++checked;
    double gB[2], gA[2];
    AreaIntegralOfGradPhi(a, b, gB);
    AreaIntegralOfGradPhi(b, a, gA);
    const double Fx = p * (gA[0] - gB[0]), Fy = p * (gA[1] - gB[1]);
    const double Gx = fa[0] + fa[2] + fa[4], Gy = fa[1] + fa[3] + fa[5];
    const double scale = p * std::max(std::hypot(gA[0], gA[1]), std::hypot(gB[0], gB[1]));
    // Two different clippings of nearly degenerate slivers: round-off ~1e-11 of the larger term.
    EXPECT_NEAR(Gx, Fx, 1e-10 * scale) << "trial " << trial;
    EXPECT_NEAR(Gy, Fy, 1e-10 * scale) << "trial " << trial;
    worst = std::max(worst, std::hypot(Gx - Fx, Gy - Fy) / scale);
  }
  EXPECT_GE(checked, 150);
  std::printf("  %d overlapping pairs, largest |edge - area| / |area term| = %.2e\n", checked, worst);
}

// For rigid motions the force is the gradient of W_AB: central differences of W under a
// translation and a rotation of A reproduce the resultant and moment on A; the nodal forces of
// generic overlapping pairs sum to zero and carry no moment.
TEST(ContactForce, ForceIsTheGradientOfTheEnergyForRigidMotions) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double p = 1e10;
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    double a[6], b[6];
    for (int q = 0; q < 3; ++q) {  // two generic triangles of size ~1, overlapping a little
      const double ang = 2.0944 * q + 0.4 * U(rng);
      a[2 * q] = std::cos(ang) * (0.8 + 0.2 * U(rng)), a[2 * q + 1] = std::sin(ang) * (0.8 + 0.2 * U(rng));
      const double bng = 2.0944 * q + 0.4 * U(rng) + U(rng);
      b[2 * q] = 1.15 + 0.2 * U(rng) + std::cos(bng) * 0.8, b[2 * q + 1] = 0.3 * U(rng) + std::sin(bng) * 0.8;
    }
    double fa[6] = {}, fb[6] = {};
    if (!ContactPairForces(a, b, p, fa, fb)) continue;
    ++checked;
    const double cx = (a[0] + a[2] + a[4]) / 3, cy = (a[1] + a[3] + a[5]) / 3;
    const double Fx = fa[0] + fa[2] + fa[4], Fy = fa[1] + fa[3] + fa[5];
    double M = 0, sx = 0, sy = 0, Mall = 0;
    for (int q = 0; q < 3; ++q) {
      M += (a[2 * q] - cx) * fa[2 * q + 1] - (a[2 * q + 1] - cy) * fa[2 * q];
      sx += fa[2 * q] + fb[2 * q], sy += fa[2 * q + 1] + fb[2 * q + 1];
      Mall += a[2 * q] * fa[2 * q + 1] - a[2 * q + 1] * fa[2 * q] + b[2 * q] * fb[2 * q + 1] - b[2 * q + 1] * fb[2 * q];
    }
    const double Fm = std::hypot(Fx, Fy);
    EXPECT_LT(std::hypot(sx, sy), 1e-12 * Fm);
    EXPECT_LT(std::fabs(Mall), 1e-12 * Fm * 3.0);
    auto W = [&](double dx, double dy, double th) {
      double m[6];
      for (int q = 0; q < 3; ++q) {
        const double rx = a[2 * q] - cx, ry = a[2 * q + 1] - cy;
        m[2 * q] = cx + dx + std::cos(th) * rx - std::sin(th) * ry;
        m[2 * q + 1] = cy + dy + std::sin(th) * rx + std::cos(th) * ry;
      }
      return ContactPairPotential(m, b, p);
    };
    const double h = 1e-6;
    const double gx = -(W(h, 0, 0) - W(-h, 0, 0)) / (2 * h), gy = -(W(0, h, 0) - W(0, -h, 0)) / (2 * h);
    const double gm = -(W(0, 0, h) - W(0, 0, -h)) / (2 * h);
    // Central differences of a C1, piecewise-smooth W: error O(h |F'|) at a kink, ~1e-6 relative.
    EXPECT_NEAR(gx, Fx, 1e-5 * Fm) << "trial " << trial;
    EXPECT_NEAR(gy, Fy, 1e-5 * Fm) << "trial " << trial;
    EXPECT_NEAR(gm, M, 1e-5 * Fm) << "trial " << trial;
  }
  EXPECT_GE(checked, 20);
}

// The stiffness that enters dt_crit: the Gershgorin row sums of the contact Jacobian (central
// differences) of face-to-face and corner contacts of mesh-like triangles stay below
// ContactNodeStiffness(p, L_max, a_min).
TEST(ContactForce, NodeStiffnessBoundsTheJacobianRows) {
  const double p = 1.0;
  ContactParameters par;
  par.penalty = p;
  const double h = 0.1, d = 0.01 * h;
  // Right isosceles triangles of legs h (a below, b above), overlapping by d = 0.01 h.
  const double configs[3][12] = {
      {0, d - h, h, d, 0, d, /**/ 0, 0, h, 0, h, h},                                   // face to face
      {0, d - h, h, d - h, 0.5 * h, d, /**/ -0.2 * h, 0, 1.2 * h, 0, 0.5 * h, h},     // vertex into a face
      {d - h, d, d, d - h, d, d, /**/ 0, 0, h, 0, 0, h}};                              // corner into corner
  for (const auto& c : configs) {
    double x[12];
    std::copy(c, c + 12, x);
    double Lmax = 0, amin = 1e300;
    for (int t = 0; t < 2; ++t) {
      const double* q = x + 6 * t;
      const double A2 = contact_detail::TwiceArea(q);
      ASSERT_GT(A2, 0);
      for (int e = 0; e < 3; ++e) {
        const double L = std::hypot(q[2 * ((e + 1) % 3)] - q[2 * e], q[2 * ((e + 1) % 3) + 1] - q[2 * e + 1]);
        Lmax = std::max(Lmax, L), amin = std::min(amin, A2 / L);
      }
    }
    double K[12][12];
    for (int j = 0; j < 12; ++j) {
      double fp[12] = {}, fm[12] = {};
      const double eps = 1e-4 * d;
      x[j] += eps;
      ContactPairForces(x, x + 6, p, fp, fp + 6);
      x[j] -= 2 * eps;
      ContactPairForces(x, x + 6, p, fm, fm + 6);
      x[j] += eps;
      for (int i = 0; i < 12; ++i) K[i][j] = -(fp[i] - fm[i]) / (2 * eps);
    }
    double worst = 0;
    for (int i = 0; i < 12; ++i) {
      double row = 0;
      for (int j = 0; j < 12; ++j) row += std::fabs(K[i][j]);
      worst = std::max(worst, row);
    }
    const double bound = ContactNodeStiffness(par, Lmax, amin);
    EXPECT_LT(worst, bound);
    std::printf("  Jacobian row sum / bound: %.3f\n", worst / bound);
  }
}

// ================================================================== friction law and history

// A on B (flat contact), one pair: a tangential displacement delta loads the stick spring to
// -k_t delta on A; a re-search (forced) keeps it; past the cap the pair slips at mu F_n and the
// dissipation is mu F_n (delta - mu F_n / k_t); apart, the spring resets.
TEST(ContactFriction, StickSpringCapAndHistoryAcrossSearches) {
  // Two triangles: A above, its bottom edge at depth d in B's top edge.
  const double d = 1e-4;
  // B = (0,0),(0.5,-1),(1,0) below y = 0; A = (0.2,-d),(0.8,-d),(0.5,1-d) above.
  std::vector<double> x = {0, 0, 0.5, -1, 1, 0, /*A*/ 0.2, -d, 0.8, -d, 0.5, 1 - d};
  const std::vector<std::int32_t> conn = {0, 1, 2, 3, 4, 5};
  const std::vector<std::int32_t> cand = {0, 1};
  ContactParameters par;
  par.penalty = 1e9, par.friction = 0.5, par.tangentialPenalty = 2e9;
  ContactModel cm(par, 0.01);
  std::vector<double> v(12, 0.0), f(12, 0.0);
  ASSERT_TRUE(cm.update(cand.data(), 2, conn.data(), x.data()));
  ASSERT_EQ(cm.pairs().size(), 1u);
  ContactStep st = cm.forces(conn.data(), x.data(), v.data(), 0.0, f.data());
  ASSERT_EQ(st.touching, 1u);
  const double Fn = std::hypot(f[0] + f[2] + f[4], f[1] + f[3] + f[5]);  // on B (element 0)
  ASSERT_GT(Fn, 0);
  EXPECT_NEAR(f[0] + f[2] + f[4], 0.0, 1e-12 * Fn);  // normal: along y only
  // Stick: A moves by delta along x (v dt), below the cap mu Fn / k_t.
  const double kt = par.tangentialPenalty, cap = par.friction * Fn, delta = 0.3 * cap / kt;
  for (int n = 3; n < 6; ++n) v[2 * n] = delta / 1e-3;
  std::fill(f.begin(), f.end(), 0.0);
  st = cm.forces(conn.data(), x.data(), v.data(), 1e-3, f.data());
  const double FtA = f[6] + f[8] + f[10];
  // Element 0 (B) is the pair's first triangle: its spring holds u = -delta, force on A = -k_t delta.
  EXPECT_NEAR(FtA, -kt * delta, 1e-9 * kt * delta);
  EXPECT_NEAR(st.tangentialEnergy, 0.5 * kt * delta * delta, 1e-9 * kt * delta * delta);
  EXPECT_EQ(st.dissipation, 0.0);
  // A forced re-search carries the spring.
  std::fill(v.begin(), v.end(), 0.0);
  ASSERT_TRUE(cm.update(cand.data(), 2, conn.data(), x.data(), nullptr, nullptr, true));
  std::fill(f.begin(), f.end(), 0.0);
  cm.forces(conn.data(), x.data(), v.data(), 1e-3, f.data());
  EXPECT_NEAR(f[6] + f[8] + f[10], -kt * delta, 1e-9 * kt * delta);
  // Slip: a further 2 cap/k_t, so the trial spring 2.3 cap/k_t exceeds the cap.
  for (int n = 3; n < 6; ++n) v[2 * n] = 2 * cap / kt / 1e-3;
  std::fill(f.begin(), f.end(), 0.0);
  st = cm.forces(conn.data(), x.data(), v.data(), 1e-3, f.data());
  EXPECT_NEAR(f[6] + f[8] + f[10], -cap, 1e-9 * cap);
  // Dissipated: the work of the mean of the force before (0.3 cap) and after (cap) over the
  // step's 2 cap/k_t, less the spring's gain (cap^2 - 0.09 cap^2)/(2 k_t): 0.845 cap^2/k_t.
  EXPECT_NEAR(st.dissipation, 0.5 * (0.3 + 1.0) * 2.0 * cap * cap / kt - 0.5 * (1.0 - 0.09) * cap * cap / kt,
              1e-9 * cap * cap / kt);
  // Total force and moment on the pair stay balanced with friction.
  double sx = 0, sy = 0, M = 0;
  for (int n = 0; n < 6; ++n) sx += f[2 * n], sy += f[2 * n + 1], M += x[2 * n] * f[2 * n + 1] - x[2 * n + 1] * f[2 * n];
  EXPECT_LT(std::hypot(sx, sy), 1e-12 * Fn);
  EXPECT_LT(std::fabs(M), 1e-12 * Fn);
  // Apart: the spring resets; back in contact it starts from zero.
  std::fill(v.begin(), v.end(), 0.0);
  for (int n = 3; n < 6; ++n) x[2 * n + 1] += 2 * d;
  std::fill(f.begin(), f.end(), 0.0);
  st = cm.forces(conn.data(), x.data(), v.data(), 1e-3, f.data());
  EXPECT_EQ(st.touching, 0u);
  // The spring's energy cap^2/(2 k_t) leaves the stored energy: booked as dissipated.
  EXPECT_NEAR(st.dissipation, 0.5 * cap * cap / kt, 1e-9 * cap * cap / kt);
  for (int n = 3; n < 6; ++n) x[2 * n + 1] -= 2 * d;
  std::fill(f.begin(), f.end(), 0.0);
  st = cm.forces(conn.data(), x.data(), v.data(), 1e-3, f.data());
  EXPECT_EQ(st.touching, 1u);
  EXPECT_NEAR(f[6] + f[8] + f[10], 0.0, 1e-12 * Fn);
}

// ================================================================== dynamics

namespace {

struct InclineResult {
  double accel = 0, maxSlide = 0, maxPenetration = 0, h = 0;
  std::size_t searches = 0, steps = 0;
};

// A block (0.1 x 0.05 m, 2 x 1 cells, rock of Table 3.2.3.1) on a fixed plane inclined at theta
// (the geometry itself is rotated; gravity points down). Settling: for 2 ms the block's velocities
// are projected on the plane normal and that normal velocity is damped (mass-proportional, rate
// omega_1 = pi c_p / (2 H), the block's first compression mode), so the block comes to rest on the
// contact springs; then it is released, undamped. accel: the change of the centre-of-mass velocity
// along the slope over [t1, t2] after the release, divided by t2 - t1.
InclineResult RunIncline(double thetaDeg, double mu, double t1, double t2) {
  const double th = thetaDeg * M_PI / 180, g = 9.81;
  const double tx = std::cos(th), ty = -std::sin(th), nx = -ty, ny = tx;  // slope (downhill), normal
  Elastic rock;
  Scene sc;
  sc.addRect(0.6, 0.05, 12, 1, -0.1 * tx + 0.05 * ty, -0.1 * ty - 0.05 * tx, tx, ty);  // plane: eta in [-0.05, 0]
  const int block = sc.addRect(0.1, 0.05, 2, 1, 0.0, 0.0, tx, ty);
  sc.finish(Rock(rock), 2580);
  for (std::size_t n = 0; n < sc.nodeBody.size(); ++n) sc.fixed[n] = sc.nodeBody[n] == 0;
  sc.gy = -g;
  const double h = 0.05;
  ContactParameters par;
  par.penalty = DefaultContactPenalty(0.0, rock.E);  // no joints here: 10 E
  par.friction = mu;
  sc.contact = ContactModel(par, DefaultContactBuffer(h));
  const double dt = 0.5 * sc.stableStep();
  const double cp = std::sqrt(rock.M() / 2580), w1 = M_PI * cp / (2 * 0.05), tSettle = 2e-3;
  InclineResult r;
  r.h = h;
  double t = 0;
  bool settling = true;
  auto extra = [&](bool velocities) {
    if (!settling) return;
    for (std::size_t n = 0; n < sc.m.size(); ++n) {
      if (sc.fixed[n]) continue;
      if (velocities) {  // keep only the normal velocity
        const double vn = sc.v[2 * n] * nx + sc.v[2 * n + 1] * ny;
        sc.v[2 * n] = vn * nx, sc.v[2 * n + 1] = vn * ny;
      } else {  // damp it
        const double vn = sc.v[2 * n] * nx + sc.v[2 * n + 1] * ny;
        sc.f[2 * n] -= w1 * sc.m[n] * vn * nx, sc.f[2 * n + 1] -= w1 * sc.m[n] * vn * ny;
      }
    }
  };
  sc.computeForces(0.0, false);
  double c[2], u[2], c0 = 0, V1 = 0;
  bool released = false, measuring = false;
  while (t < tSettle + t2) {
    settling = t < tSettle;
    sc.step(dt, false, extra);
    t += dt;
    ++r.steps;
    for (std::size_t n = 0; n < sc.m.size(); ++n)  // penetration below the plane's surface (eta < 0)
      if (!sc.fixed[n]) r.maxPenetration = std::max(r.maxPenetration, -(sc.x[2 * n] * nx + sc.x[2 * n + 1] * ny));
    if (settling) continue;
    sc.com(block, c, u);
    const double s = c[0] * tx + c[1] * ty, vs = u[0] * tx + u[1] * ty;
    if (!released) c0 = s, released = true;
    r.maxSlide = std::max(r.maxSlide, std::fabs(s - c0));
    if (!measuring && t >= tSettle + t1) V1 = vs, t1 = t - tSettle, measuring = true;
    if (t >= tSettle + t2) r.accel = (vs - V1) / (t - tSettle - t1);
  }
  r.searches = sc.contact.search().searches();
  return r;
}

}  // namespace

// theta = 30 deg, mu = 0.3: the block slides with a = g (sin theta - mu cos theta) = 2.356 m/s^2,
// measured over 0.02-0.12 s after the release, within 2 %; the penetration stays below 5 % of h.
TEST(ContactDynamics, BlockSlidesDownAnInclineWithCoulombFriction) {
  const InclineResult r = RunIncline(30.0, 0.3, 0.02, 0.12);
  const double th = M_PI / 6, expected = 9.81 * (std::sin(th) - 0.3 * std::cos(th));
  std::printf("  slide: a = %.5f m/s^2 (expected %.5f, rel. error %.2e), max penetration %.2e h, %zu steps, %zu searches\n",
              r.accel, expected, r.accel / expected - 1, r.maxPenetration / r.h, r.steps, r.searches);
  EXPECT_NEAR(r.accel, expected, 0.02 * expected);
  EXPECT_LT(r.maxPenetration, 0.05 * r.h);
  EXPECT_GT(r.searches, 1u);  // it slid past the buffer: the history went through searches
}

// theta = 15 deg < atan(0.3) = 16.7 deg: the block sticks, its centre moving by less than 1e-3 h
// over 0.1 s after the release.
TEST(ContactDynamics, BlockSticksOnAnInclineBelowTheFrictionAngle) {
  const InclineResult r = RunIncline(15.0, 0.3, 0.02, 0.1);
  std::printf("  stick: max slide %.3e h, max penetration %.2e h, %zu steps\n", r.maxSlide / r.h,
              r.maxPenetration / r.h, r.steps);
  EXPECT_LT(r.maxSlide, 1e-3 * r.h);
  EXPECT_LT(r.maxPenetration, 0.05 * r.h);
}

// Head-on frictionless impact of two elastic blocks (rock; 3x2 and 2x3 cells, offset vertically so
// no nodes meet) at +-1 m/s, undamped: kinetic + element strain + contact energy stays within 1 %
// of the initial kinetic energy through the impact, the penetration below 5 % of h, and the
// blocks separate. Run with the rule's penalty (10 E) and with a soft one (0.05 E) that makes the
// contact energy a large share at the peak.
TEST(ContactDynamics, ElasticImpactConservesEnergyAndSeparates) {
  Elastic rock;
  for (double ratio : {10.0, 0.05}) {
    Scene sc;
    const double gap = 1e-4, h = 0.05;
    const int A = sc.addRect(0.15, 0.1, 3, 2, -0.15 - 0.5 * gap, 0.0);
    const int B = sc.addRect(0.1, 0.12, 2, 3, 0.5 * gap, -0.013);
    sc.finish(Rock(rock), 2580);
    ContactParameters par;
    par.penalty = ratio * rock.E;
    sc.contact = ContactModel(par, DefaultContactBuffer(h));
    for (std::size_t n = 0; n < sc.m.size(); ++n) sc.v[2 * n] = sc.nodeBody[n] == A ? 1.0 : -1.0;
    const double dt = 0.3 * sc.stableStep();
    sc.computeForces(0.0, true);
    const double E0 = sc.kinetic() + CstStrainEnergy(sc.ref.size(), sc.conn.data(), sc.ref.data(), sc.mat, sc.x.data());
    double worst = 0, peakContact = 0, maxPen = 0;
    std::size_t touching = 0;
    int steps = 0;
    auto none = [](bool) {};
    for (double t = 0; t < 2e-3; t += dt, ++steps) {
      const ContactStep st = sc.step(dt, true, none);
      touching = st.touching;
      const double U = CstStrainEnergy(sc.ref.size(), sc.conn.data(), sc.ref.data(), sc.mat, sc.x.data());
      const double E = sc.kinetic() + U + st.potentialEnergy();
      worst = std::max(worst, std::fabs(E - E0) / E0);
      peakContact = std::max(peakContact, st.potentialEnergy() / E0);
      double xa = -1e300, xb = 1e300;
      for (std::size_t n = 0; n < sc.m.size(); ++n) {
        if (sc.nodeBody[n] == A) xa = std::max(xa, sc.x[2 * n]);
        else xb = std::min(xb, sc.x[2 * n]);
      }
      maxPen = std::max(maxPen, xa - xb);
    }
    double c[2], uA[2], uB[2];
    sc.com(A, c, uA), sc.com(B, c, uB);
    std::printf("  impact p_c = %.2g E: max |dE|/E0 = %.2e, peak contact energy %.3f E0, max penetration %.2e h, "
                "v_A %.4f v_B %.4f m/s, %d steps of %.3g s\n",
                ratio, worst, peakContact, maxPen / h, uA[0], uB[0], steps, dt);
    EXPECT_LT(worst, 0.01) << "p_c/E " << ratio;
    if (ratio >= 10) {
      EXPECT_LT(maxPen, 0.05 * h);
    }
    EXPECT_GT(peakContact, 0.0);
    EXPECT_EQ(touching, 0u) << "still touching at the end";
    EXPECT_GT(uB[0] - uA[0], 0.5) << "not separating";
  }
}
