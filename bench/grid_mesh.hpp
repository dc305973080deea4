// The structured FDEM mesh of the kernel benchmarks (fdem_bench, fdem_scaling): n x n squares of
// side h, two triangles each, every triangle with its own nodes and a joint on every interior edge.
#pragma once
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "physics/fdem/cst.hpp"
#include "physics/fdem/joint.hpp"
#include "physics/fdem/model.hpp"

namespace breakout::bench {

using fdem::CstReference;
using fdem::Joint;
using fdem::CstLumpedMass;
using fdem::MakeReference;

inline double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Model {
  std::vector<double> x, v, f, invMass;
  std::vector<std::int32_t> conn;
  std::vector<CstReference> ref;
  std::vector<Joint> joints;
};

// n x n squares, two triangles each, every triangle with its own nodes, joints on interior edges.
inline Model Build(int n, double h) {
  Model m;
  std::map<std::pair<long, long>, std::pair<std::int32_t, std::int32_t>> edges;
  auto id = [n](int i, int j) { return static_cast<long>(j) * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const long q[4] = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      const long tri[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
      for (const auto& t : tri) {
        const std::int32_t base = static_cast<std::int32_t>(m.x.size() / 2);
        for (int k = 0; k < 3; ++k) {
          const long g = t[k];
          m.x.push_back(h * (g % (n + 1)));
          m.x.push_back(h * (g / (n + 1)));
          m.conn.push_back(base + k);
        }
        for (int k = 0; k < 3; ++k) {
          const long p = t[k], r = t[(k + 1) % 3];
          const auto key = std::make_pair(std::min(p, r), std::max(p, r));
          auto it = edges.find(key);
          if (it == edges.end()) {
            edges[key] = {base + k, base + (k + 1) % 3};
          } else {
            m.joints.push_back({it->second.first, it->second.second, base + (k + 1) % 3, base + k, h});
            edges.erase(it);
          }
        }
      }
    }
  const size_t ne = m.conn.size() / 3;
  m.ref.resize(ne);
  std::vector<double> mass(m.x.size() / 2, 0.0);
  for (size_t e = 0; e < ne; ++e)
    MakeReference(&m.x[2 * m.conn[3 * e]], &m.x[2 * m.conn[3 * e + 1]], &m.x[2 * m.conn[3 * e + 2]], m.ref[e]);
  CstLumpedMass(ne, m.conn.data(), m.ref.data(), 2580, mass.data());
  m.invMass.resize(mass.size());
  for (size_t i = 0; i < mass.size(); ++i) m.invMass[i] = 1.0 / mass[i];
  m.v.assign(m.x.size(), 0.0);
  for (size_t i = 0; i < m.v.size(); ++i) m.v[i] = 1e-4 * std::sin(0.1 * i);
  m.f.assign(m.x.size(), 0.0);
  return m;
}

// The same grid as an FdemMesh (what FdemSystem::init and the partition read): the two elements
// of each joint and the grid vertex of each node copy.
inline fdem::FdemMesh GridFdemMesh(const Model& m, int n, double h) {
  fdem::FdemMesh fm;
  fm.x0 = m.x;
  fm.triangles = m.conn;
  fm.joints = m.joints;
  for (const auto& j : m.joints) fm.jointElements.push_back(j.a1 / 3), fm.jointElements.push_back(j.a2 / 3);
  fm.fractureZone.assign(m.ref.size(), 1);
  for (std::size_t i = 0; i < m.x.size() / 2; ++i)
    fm.nodeVertex.push_back(static_cast<std::int32_t>(std::lround(m.x[2 * i] / h) + (n + 1) * std::lround(m.x[2 * i + 1] / h)));
  return fm;
}

}  // namespace breakout::bench
