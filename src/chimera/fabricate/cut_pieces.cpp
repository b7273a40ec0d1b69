// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/cut_pieces.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <map>

#include "chimera/core/geometry.hpp"
#include "chimera/core/point_index.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/fabricate/solid_boolean.hpp"
#include "chimera/fabricate/solid_primitives.hpp"

namespace chimera {

std::vector<Mesh> split_components(const Mesh& m) {
  Eigen::VectorXi fc;
  const int n = connected_components(m.F, static_cast<int>(m.V.rows()), fc);
  std::vector<Mesh> out(n);
  std::vector<std::vector<int>> faces(n);
  for (int f = 0; f < m.F.rows(); ++f) faces[fc(f)].push_back(f);
  for (int c = 0; c < n; ++c) {
    std::map<int, int> remap;
    std::vector<int> order;
    for (int f : faces[c])
      for (int k = 0; k < 3; ++k)
        if (remap.emplace(m.F(f, k), static_cast<int>(order.size())).second) order.push_back(m.F(f, k));
    out[c].V.resize(order.size(), 3);
    for (size_t i = 0; i < order.size(); ++i) out[c].V.row(i) = m.V.row(order[i]);
    out[c].F.resize(faces[c].size(), 3);
    for (size_t i = 0; i < faces[c].size(); ++i)
      for (int k = 0; k < 3; ++k) out[c].F(i, k) = remap[m.F(faces[c][i], k)];
  }
  return out;
}

Result<std::vector<Mesh>> cut_pieces(const Mesh& surface, const std::vector<int>& vertex_piece,
                                     const std::vector<PieceCut>& cuts, const CutPiecesOptions& o,
                                     double* dropped_volume) {
  const int np = static_cast<int>(cuts.size()) + 1;
  std::vector<int> parent(np, -1);
  for (const auto& c : cuts) {
    if (c.child <= c.parent || c.child >= np || c.parent < 0) return internal_error("", "cuts out of order");
    parent[c.child] = c.parent;
  }
  auto in_subtree = [&](int p, int root) {
    while (p >= 0 && p != root) p = parent[p];
    return p == root;
  };
  const PointIndex index(surface.V);
  const double big = 4 * bounding_box(surface.V).diagonal() + 1;
  std::vector<Mesh> pieces(np);
  pieces[0].V = surface.V;
  pieces[0].F = surface.F;
  for (const auto& c : cuts) {
    const Eigen::Vector3d n = c.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    // Lateral extent of the child near the plane.
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int i = 0; i < surface.V.rows(); ++i) {
      if (!in_subtree(vertex_piece[i], c.child)) continue;
      const Eigen::Vector3d x = surface.V.row(i).transpose() - c.point;
      const double h = x.dot(n);
      if (h < -0.25 * c.reach || h > c.reach) continue;
      const Eigen::Vector2d q(x.dot(u), x.dot(v));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    if (!(lo.array() <= hi.array()).all()) return bad_input("", "no surface of the part near its joint cut");
    const Eigen::Vector2d pad = ((hi - lo) * o.lateral_margin).cwiseMax(Eigen::Vector2d::Constant(o.min_lateral));
    lo -= pad;
    hi += pad;
    Eigen::Matrix3d R;
    R.col(0) = u;
    R.col(1) = v;
    R.col(2) = n;
    auto cutter = [&](double start) {
      const Eigen::Vector2d m = (lo + hi) / 2;
      const Eigen::Vector3d centre = c.point + m.x() * u + m.y() * v + (start + big / 2) * n;
      return box_solid(centre, R, Eigen::Vector3d((hi.x() - lo.x()) / 2, (hi.y() - lo.y()) / 2, big / 2));
    };
    const Mesh& P = pieces[c.parent];
    auto child = solid_boolean(P, cutter(c.gap), BooleanOp::Intersection);
    if (!child) return child.error();
    auto rest = solid_boolean(P, cutter(0.0), BooleanOp::Difference);
    if (!rest) return rest.error();
    // Reunite stray components with their owners.
    Mesh to_child, to_parent;
    auto owner_is_child = [&](const Mesh& comp) {
      int yes = 0;
      for (int i = 0; i < comp.V.rows(); ++i) {
        const int k = index.nearest(comp.V.row(i).transpose()).first;
        if (k >= 0 && in_subtree(vertex_piece[k], c.child)) ++yes;
      }
      return 2 * yes > comp.V.rows();
    };
    for (int side = 0; side < 2; ++side)
      for (auto& comp : split_components(side == 0 ? *child : *rest)) {
        if (std::abs(mass_properties(comp.V, comp.F).volume) < o.sliver_volume) continue;
        append_mesh(owner_is_child(comp) ? to_child : to_parent, comp);
      }
    // Components of one side are disjoint, so appending is already their union; those that came
    // from the other side touch it along the cutter's faces and need a real union.
    // A stray that touches its owner only along a cutter face can make the union touch itself
    // after rounding; such a stray is left out and its volume reported (dropped_volume).
    auto unite = [&](Mesh& acc, const Mesh& add) -> Status {
      for (auto& comp : split_components(add)) {
        if (acc.F.rows() == 0) {
          acc = comp;
          continue;
        }
        auto u2 = solid_boolean(acc, comp, BooleanOp::Union);
        if (!u2) {
          if (dropped_volume) *dropped_volume += std::abs(mass_properties(comp.V, comp.F).volume);
          continue;
        }
        acc = std::move(*u2);
      }
      return {};
    };
    Mesh a, b;
    if (auto st = unite(a, to_child); !st) return st.error();
    if (auto st = unite(b, to_parent); !st) return st.error();
    if (a.F.rows() == 0) return bad_input("", "a cut left its part empty");
    pieces[c.child] = std::move(a);
    pieces[c.parent] = std::move(b);
  }
  return pieces;
}

}  // namespace chimera
