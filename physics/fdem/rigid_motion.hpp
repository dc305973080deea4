// The rigid rotation of a body from its nodes' reference and current positions: the sine of the
// best-fit rotation angle about the reference centroid for small strains,
//   sin(theta) = sum_i r_i x u_i / sum_i |r_i|^2,   r_i = X_i - X_c,  u_i = x_i - X_i,
// exact for a rigid rotation (r x (R r) = |r|^2 sin(theta)); a strain adds nothing for a
// symmetric (point-reflection) node set and little otherwise. An FDEM scene loaded only by
// tractions has nothing that holds its rotation: under compression a round-off rotation grows
// (a block turned over in 0.06 s, docs/tutorial-user-mesh.md), and this measure says so.
#pragma once
#include <cstddef>

namespace breakout::fdem {

inline double RigidRotationSine(const double* x0, const double* x, std::size_t nodes) {
  if (nodes == 0) return 0.0;
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < nodes; ++i) cx += x0[2 * i], cy += x0[2 * i + 1];
  cx /= nodes, cy /= nodes;
  double cross = 0, norm = 0;
  for (std::size_t i = 0; i < nodes; ++i) {
    const double rx = x0[2 * i] - cx, ry = x0[2 * i + 1] - cy;
    const double ux = x[2 * i] - x0[2 * i], uy = x[2 * i + 1] - x0[2 * i + 1];
    cross += rx * uy - ry * ux, norm += rx * rx + ry * ry;
  }
  return norm > 0 ? cross / norm : 0.0;
}

}  // namespace breakout::fdem
