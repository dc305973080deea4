// Bonded FDEM throughput (one core): constant-strain triangles, every interior edge an intact
// joint, explicit central-difference update, on structured meshes of 1e4, 1e5 and 1e6 triangles.
// Prints triangle-steps per second, the bytes the kernel streams per triangle-step, the same
// machine's STREAM-triad bandwidth measured in this run, and a bare CST-only loop for reference.
// Usage: fdem_bench [max_triangles] [fracture | roofline]   (default 1e6; "fracture": only the fracture
// table; "roofline": the kernels against the ceilings measured in the same run, at max_triangles)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <petscsys.h>

#include "app/mechanics.hpp"
#include "physics/analytic/elasticity.hpp"
#include "physics/fdem/laws/munjiza_mixed.hpp"
#include "physics/fdem/system.hpp"
#include "physics/fdem/cst.hpp"
#include "physics/fdem/joint.hpp"
#include "grid_mesh.hpp"

using namespace breakout;
using namespace breakout::fdem;
using namespace breakout::bench;

namespace {

double Triad(size_t n) {
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
  double best = 1e30;
  for (int r = 0; r < 5; ++r) {
    const double t0 = Now();
    for (size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    best = std::min(best, Now() - t0);
  }
  std::printf("# (triad check %.1f)\n", a[n / 2]);
  return 3.0 * 8.0 * n / best;  // bytes per second (write-allocate not counted)
}

// The CST force loop with Eigen's fixed-size 2x2 types (CstStress), as cst.hpp had it first: kept
// to show what the hand-written loop in cst.hpp gains.
void EigenCstForces(size_t ne, const std::int32_t* conn, const CstReference* ref, const CstMaterial& m, const double* x,
                    const double* v, double* f) {
  for (size_t e = 0; e < ne; ++e) {
    const std::int32_t a = conn[3 * e], b = conn[3 * e + 1], c = conn[3 * e + 2];
    const Mat2 T = CstStress(m, ref[e], x + 2 * a, x + 2 * b, x + 2 * c, v + 2 * a, v + 2 * b, v + 2 * c, nullptr);
    const Vec2 mab(x[2 * b + 1] - x[2 * a + 1], -(x[2 * b] - x[2 * a]));
    const Vec2 mbc(x[2 * c + 1] - x[2 * b + 1], -(x[2 * c] - x[2 * b]));
    const Vec2 mca(x[2 * a + 1] - x[2 * c + 1], -(x[2 * a] - x[2 * c]));
    const Vec2 fa = -0.5 * T * (mca + mab), fb = -0.5 * T * (mab + mbc), fc = -0.5 * T * (mbc + mca);
    f[2 * a] += fa[0], f[2 * a + 1] += fa[1];
    f[2 * b] += fb[0], f[2 * b + 1] += fb[1];
    f[2 * c] += fc[0], f[2 * c + 1] += fc[1];
  }
}

// Time integration of the production FdemSystem: the fused loop alone, and the same loop driven
// by PETSc TS (breakout's own type and TSBASICSYMPLECTIC type 1).
void TimeIntegration(const Model& m, const CstMaterial& mat, const JointMaterial& jm, long steps, fdem::Damping damping) {
  fdem::FdemMesh fm;
  fm.x0 = m.x;
  fm.triangles = m.conn;
  fm.joints = m.joints;
  fdem::FdemParameters par;
  par.cst = mat;
  par.joint = jm;
  par.damping = damping;
  auto fresh = [&](fdem::FdemSystem& sys) {
    sys.init(fm, par);
    for (size_t i = 0; i < 2 * sys.nodes(); ++i) sys.v()[i] = 1e-4 * std::sin(0.1 * i);
  };
  fdem::FdemSystem sys;
  fresh(sys);
  const double dt = 0.5 * sys.criticalTimeStep(100);
  double best[3] = {1e30, 1e30, 1e30};
  for (int rep = 0; rep < 3; ++rep) {
    fresh(sys);
    double t0 = Now();
    size_t bad;
    bool nonFinite;
    for (long s = 0; s < steps; ++s) sys.step(dt, 1.0, &bad, &nonFinite);
    best[0] = std::min(best[0], Now() - t0);
    for (int k = 0; k < 2; ++k) {
      fresh(sys);
      MechanicsOptions mech;
      FdemOptions fo;
      fo.stop = false;
      fo.monitorSeconds = 0;
      fo.maxSteps = steps;
      fo.ts = k == 0 ? FdemOptions::Ts::CentralDifference : FdemOptions::Ts::BasicSymplectic;
      FdemTsRun run;
      t0 = Now();
      IntegrateFdem(sys, mech, fo, dt, run);
      best[1 + k] = std::min(best[1 + k], Now() - t0);
    }
  }
  const double ts = static_cast<double>(m.ref.size()) * steps;
  std::printf("%s,%zu,%zu,%ld,%.4g,%.4g,%.4g,%.3f,%.3f\n", damping == fdem::Damping::Local ? "local" : "none",
              m.ref.size(), m.joints.size(), steps, ts / best[0], ts / best[1],
              ts / best[2], best[1] / best[0] - 1, best[2] / best[0] - 1);
}

// Fracture throughput: the munjiza-mixed law with contact over every element, a share of the
// joints broken from the start (pre-existing cracks, so contact is active across them), against
// the bonded elastic law on the same mesh in the same run.
void FractureThroughput(int n, double h, const CstMaterial& mat, const JointMaterial& jm, double brokenShare,
                        long steps) {
  Model m = Build(n, h);
  const fdem::FdemMesh fm = GridFdemMesh(m, n, h);
  // Both systems are built first and timed in turns, best of five, so that the two figures
  // (and their ratio) see the same machine: the bonded step itself varies by +-15 % between
  // runs here.
  fdem::FdemSystem sys[2];
  double dt[2];
  for (int law = 0; law < 2; ++law) {
    fdem::FdemParameters par;
    par.cst = mat;
    par.joint = jm;
    par.damping = fdem::Damping::Local;
    if (law == 1) {
      par.jointLaw = fdem::JointLawChoice::Of<fdem::MunjizaMixedLaw>({});  // G_I 10, G_II 30, c 3.5 MPa, tan phi 0.39
      par.contact = true;
      par.contactParameters.penalty = jm.pn * 0.707 / 6;  // p_n a/(6h) for these right triangles
      par.contactParameters.friction = 0.39;
    }
    sys[law].init(fm, par);
    if (law == 1)
      for (size_t j = 0; j < sys[law].joints(); j += static_cast<size_t>(std::lround(1.0 / brokenShare)))
        sys[law].breakJoint(j);
    for (size_t i = 0; i < 2 * sys[law].nodes(); ++i) sys[law].v()[i] = 1e-4 * std::sin(0.1 * i);
    dt[law] = 0.5 * sys[law].criticalTimeStep(50);
    size_t bad;
    bool nonFinite;
    for (int w = 0; w < 3; ++w) sys[law].step(dt[law], 1.0, &bad, &nonFinite);  // contact list built
  }
  double best[2] = {INFINITY, INFINITY};
  for (int rep = 0; rep < 5; ++rep)
    for (int law = 0; law < 2; ++law) {
      size_t bad;
      bool nonFinite;
      const double t0 = Now();
      for (long s = 0; s < steps; ++s) sys[law].step(dt[law], 1.0, &bad, &nonFinite);
      best[law] = std::min(best[law], Now() - t0);
    }
  const double rate[2] = {static_cast<double>(sys[0].elements()) * steps / best[0],
                          static_cast<double>(sys[1].elements()) * steps / best[1]};
  const size_t pairs = sys[1].fracture().contactPairs;
  std::printf("%zu,%zu,%.2f,%zu,%ld,%.4g,%.4g,%.3f\n", m.ref.size(), m.joints.size(), brokenShare, pairs, steps,
              rate[0], rate[1], rate[1] / rate[0]);
}

// ---- The roofline account (`fdem_bench N roofline`) ----------------------------------------
// Ceilings measured in this run on this core: the mul+add rate of a vectorised loop on data in L1
// (no FMA: the code is compiled without contraction, so a multiply and an add are two
// instructions), the rate of divisions in vector lanes, and the STREAM triad. Each kernel's work
// per element is counted from its source (the counts below, by hand, operation by operation), its
// bytes from the arrays it touches once per step.
// The best of five times of `reps` calls of body().
template <class Body>
double BestOfFive(long reps, Body&& body) {
  double best = 1e30;
  for (int r = 0; r < 5; ++r) {
    const double t0 = Now();
    for (long k = 0; k < reps; ++k) body();
    best = std::min(best, Now() - t0);
  }
  return best;
}
double MulAddCeiling() {  // flops per second
  constexpr int n = 512;  // 4 KiB: in L1
  alignas(64) double a[n];
  for (int i = 0; i < n; ++i) a[i] = 1.0 + 1e-3 * i;
  const double b = 0.999999, c = 1e-7;
  const long reps = 200000;
  const double best = BestOfFive(reps, [&] {
#pragma omp simd
    for (int i = 0; i < n; ++i) a[i] = a[i] * b + c;
    asm volatile("" : : "r"(a) : "memory");
  });
  std::printf("# (mul+add check %.6f)\n", a[7]);
  return 2.0 * n * reps / best;
}
double DivisionCeiling() {  // divisions per second, in vector lanes
  constexpr int n = 512;
  alignas(64) double a[n], d[n];
  for (int i = 0; i < n; ++i) a[i] = 1.0 + 1e-3 * i, d[i] = 1.0000001 + 1e-9 * i;
  const long reps = 50000;
  const double best = BestOfFive(reps, [&] {
#pragma omp simd
    for (int i = 0; i < n; ++i) a[i] = a[i] / d[i];
    asm volatile("" : : "r"(a) : "memory");
  });
  std::printf("# (division check %.6f)\n", a[7]);
  return static_cast<double>(n) * reps / best;
}

// Operations per element and step, counted from the source (adds/subtracts and multiplies as
// flops; divisions and square roots apart, as they run on a slower unit).
struct KernelCount {
  const char* name;
  double flops, divisions, sqrts, bytes;  // per element (triangle, joint, node)
};
// CstChunkForces<false> and the gather/scatter (cst.hpp): 42 multiplies, 39 adds; reads conn 12 B,
// the reference inverse 32 B, 6 coordinates 48 B, reads and writes 6 force components 96 B.
constexpr KernelCount kCstCount{"CST forces undamped (cst.hpp)", 81, 0, 0, 12 + 32 + 48 + 96};
// JointForcesFractureRange, intact joint (laws/munjiza_mixed.hpp): gather 15 flops and a square
// root, both ends' law and forces 2 x 28 flops + 2 divisions, the direction 3 divisions (u_x, u_y,
// 1/h) and the weight 1, the scatter 8; reads the joint 24 B, 8 coordinates 64 B, 2 damages 16 B, the
// broken byte, reads and writes 8 force components 128 B.
constexpr KernelCount kJointCount{"joints munjiza-mixed intact (laws/munjiza_mixed.hpp)", 80, 5, 1, 24 + 64 + 16 + 1 + 128};
// JointForces (joint.hpp), the elastic law: gather 15 and a square root, 2 divisions (1/L, 1/h),
// direction and stiffnesses 8, each end 15 (delta, slip, r, fn, ft, fx, fy), the scatter 8.
constexpr KernelCount kElasticJointCount{"joints elastic (joint.hpp)", 61, 2, 1, 24 + 64 + 128};

void Roofline(const Model& m0, double triad) {
  Model m = m0;
  const double peak = MulAddCeiling(), div = DivisionCeiling();
  const size_t ne = m.ref.size(), nj = m.joints.size();
  const analytic::Elastic e;
  const CstMaterial mat{e.G(), e.lambda(), 0.0};
  const JointMaterial jm{2.35e11, 2.35e12, 0.81e6};
  FractureMaterial fm;
  fm.pn = jm.pn, fm.pt = jm.pt, fm.ft = jm.ft, fm.GI = 10, fm.cohesion = 3.5e6, fm.tanPhi = 0.39, fm.GII = 30;
  JointState state;
  state.resize(nj);
  const long steps = std::max(20L, 20000000L / static_cast<long>(ne));
  auto best = [&](auto&& kernel) { return BestOfFive(steps, kernel); };
  const double tCst = best([&] { CstForces(0, ne, m.conn.data(), m.ref.data(), mat, m.x.data(), m.v.data(), m.f.data(), nullptr); });
  const double tJoint = best([&] { JointForcesFracture(0, nj, m.joints.data(), fm, state, m.x.data(), m.f.data(), 0.0); });
  const double tElastic = best([&] { JointForces(0, nj, m.joints.data(), jm, m.x.data(), m.f.data()); });
  std::printf("\nroofline, %zu triangles, %zu joints (best of 5; ceilings measured now: mul+add %.3g Gflop/s, divisions "
              "%.3g G/s, triad %.1f GB/s)\n",
              ne, nj, peak / 1e9, div / 1e9, triad / 1e9);
  std::printf("kernel,elements_per_s,flops_per_element,divisions_per_element,sqrts_per_element,bytes_per_element,"
              "gflops,fraction_of_muladd,fraction_of_division_rate,gbytes_per_s,fraction_of_triad\n");
  for (auto [k, n, t] : {std::tuple{kCstCount, ne, tCst}, std::tuple{kJointCount, nj, tJoint},
                         std::tuple{kElasticJointCount, nj, tElastic}}) {
    const double rate = static_cast<double>(n) * steps / t;
    std::printf("%s,%.4g,%.0f,%.0f,%.0f,%.0f,%.3g,%.3f,%.3f,%.3g,%.3f\n", k.name, rate, k.flops, k.divisions, k.sqrts,
                k.bytes, rate * k.flops / 1e9, rate * k.flops / peak, rate * k.divisions / div, rate * k.bytes / 1e9,
                rate * k.bytes / triad);
  }
}

}  // namespace

int main(int argc, char** argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  const long maxTriangles = argc > 1 ? std::atol(argv[1]) : 1000000;
  const bool fractureOnly = argc > 2 && std::string(argv[2]) == "fracture";
  if (argc > 2 && std::string(argv[2]) == "roofline") {
    const double bw = Triad(1 << 24);
    Roofline(Build(static_cast<int>(std::lround(std::sqrt(maxTriangles / 2.0))), 0.01), bw);
    PetscCall(PetscFinalize());
    return 0;
  }
  const analytic::Elastic e;
  const CstMaterial mat{e.G(), e.lambda(), 0.0};
  const JointMaterial jm{2.35e11, 2.35e12, 0.81e6};  // report 3.5 penalties, Table 3.2.3.1 f_t
  if (!fractureOnly) {
    const double bw = Triad(1 << 24);
    std::printf("STREAM triad (this run): %.1f GB/s\n", bw / 1e9);
    std::printf("triangles,joints,nodes,steps,cst_only_tri_steps_per_s,bonded_tri_steps_per_s,bytes_per_tri_step,"
                "fraction_of_triad,bytes_per_triangle\n");
    for (long target : {10000L, 100000L, 1000000L}) {
      if (target > maxTriangles) break;
      const int n = static_cast<int>(std::lround(std::sqrt(target / 2.0)));
      Model m = Build(n, 0.01);
      const size_t ne = m.ref.size(), nj = m.joints.size(), nn = m.x.size() / 2;
      const double dt = 1e-8;
      const long steps = std::max(20L, 20000000L / static_cast<long>(ne));
      double tCst = 0, tAll = 0;
      for (int pass = 0; pass < 2; ++pass) {
        const double t0 = Now();
        for (long s = 0; s < steps; ++s) {
          std::fill(m.f.begin(), m.f.end(), 0.0);
          CstForces(0, ne, m.conn.data(), m.ref.data(), mat, m.x.data(), m.v.data(), m.f.data(), nullptr);
          if (pass == 1) JointForces(0, nj, m.joints.data(), jm, m.x.data(), m.f.data());
          for (size_t i = 0; i < 2 * nn; ++i) {
            m.v[i] += dt * m.f[i] * m.invMass[i / 2];
            m.x[i] += dt * m.v[i];
          }
        }
        (pass ? tAll : tCst) = Now() - t0;
      }
      // Streamed per step: conn 12 B + reference 40 B per triangle; per node x, v, f (read+write)
      // and 1/m; per joint 24 B.
      const double bytes = 52.0 * ne + nn * (16 + 16 + 16 + 16 + 16 + 16 + 8) + 24.0 * nj;
      const double triSteps = static_cast<double>(ne) * steps;
      const double memory = 52.0 * ne + nn * (16 + 16 + 16 + 8) + 24.0 * nj;
      std::printf("%zu,%zu,%zu,%ld,%.4g,%.4g,%.0f,%.3f,%.0f\n", ne, nj, nn, steps, triSteps / tCst, triSteps / tAll,
                  bytes / ne, (bytes * steps / tAll) / bw, memory / ne);
    }

    // Eigen (cst.hpp) against the same CST loop written by hand, 1e5 triangles, best of 5.
    {
      Model m = Build(static_cast<int>(std::lround(std::sqrt(std::min(maxTriangles, 100000L) / 2.0))), 0.01);
      const size_t ne = m.ref.size();
      const long steps = std::max(20L, 20000000L / static_cast<long>(ne));
      double tE = 1e30, tH = 1e30;
      for (int r = 0; r < 5; ++r) {
        double t0 = Now();
        for (long s = 0; s < steps; ++s) CstForces(0, ne, m.conn.data(), m.ref.data(), mat, m.x.data(), m.v.data(), m.f.data(), nullptr);
        tH = std::min(tH, Now() - t0);
        t0 = Now();
        for (long s = 0; s < steps; ++s) EigenCstForces(ne, m.conn.data(), m.ref.data(), mat, m.x.data(), m.v.data(), m.f.data());
        tE = std::min(tE, Now() - t0);
      }
      std::printf("\nCST forces, %zu triangles: cst.hpp (hand-written) %.4g triangles/s, Eigen 2x2 version %.4g triangles/s "
                  "(Eigen/hand time %.3f)\n",
                  ne, ne * steps / tH, ne * steps / tE, tE / tH);
    }

    // TS overhead: the production FdemSystem (all joints intact, local damping), best of 3.
    std::printf("\ntime integration (FdemSystem, all joints intact)\n"
                "damping,triangles,joints,steps,bare_loop_tri_steps_per_s,ts_breakoutcd_tri_steps_per_s,"
                "ts_basicsymplectic_tri_steps_per_s,overhead_breakoutcd,overhead_basicsymplectic\n");
    for (long target : {10000L, 100000L, 1000000L}) {
      if (target > maxTriangles) break;
      Model m = Build(static_cast<int>(std::lround(std::sqrt(target / 2.0))), 0.01);
      for (auto d : {fdem::Damping::None, fdem::Damping::Local})
        TimeIntegration(m, mat, jm, std::max(100L, 10000000L / static_cast<long>(m.ref.size())), d);  // (100 steps at least: TS's set-up is not the step's cost)
    }
  }
  std::printf("\nfracture and contact (munjiza-mixed, contact over every element, a share of the joints broken;\n"
              "local damping) against bonded (elastic joints) on the same mesh, timed in turns, best of 5\n"
              "triangles,joints,broken_share,contact_pairs,steps,bonded_tri_steps_per_s,fracture_tri_steps_per_s,ratio\n");
  for (long target : {10000L, 100000L}) {
    if (target > maxTriangles) break;
    const int n = static_cast<int>(std::lround(std::sqrt(target / 2.0)));
    FractureThroughput(n, 0.01, mat, jm, 0.1, std::max(20L, 10000000L / target));
  }
  PetscCall(PetscFinalize());
  return 0;
}
