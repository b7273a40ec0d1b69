// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/cut_pieces.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "chimera/core/face_subsets.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/point_index.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/fabricate/solid_boolean.hpp"
#include "chimera/fabricate/solid_primitives.hpp"

namespace chimera {

std::vector<Mesh> split_components(const Mesh& m) {
  std::vector<Mesh> out;
  for (const std::vector<int>& faces : component_faces(m.F, static_cast<int>(m.V.rows()))) {
    FaceSubset c = compact_faces(m.V, m.F, faces);
    out.emplace_back();
    out.back().V = std::move(c.V);
    out.back().F = std::move(c.F);
  }
  return out;
}

Result<std::vector<Mesh>> cut_pieces(const Mesh& surface, const std::vector<int>& vertex_piece,
                                     const std::vector<PieceCut>& cuts, const CutPiecesOptions& o,
                                     double* dropped_volume, int* failed_cut) {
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
      if (h < -0.25 * c.reach) continue;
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
    // The child's box is inset by the gap on every side, so where the box's sides cut through
    // material (a shoulder in the chest) child and parent are apart by the gap there too.
    auto cutter = [&](double start, double inset) {
      const Eigen::Vector2d m = (lo + hi) / 2;
      const Eigen::Vector3d centre = c.point + m.x() * u + m.y() * v + (start + big / 2) * n;
      return box_solid(centre, R, Eigen::Vector3d((hi.x() - lo.x()) / 2 - inset, (hi.y() - lo.y()) / 2 - inset, big / 2));
    };
    const Mesh& P = pieces[c.parent];
    auto child = solid_boolean(P, cutter(c.gap, c.gap), BooleanOp::Intersection);
    if (!child) return child.error();
    auto rest = solid_boolean(P, cutter(0.0, 0.0), BooleanOp::Difference);
    if (!rest) return rest.error();
    // Components on the wrong side of the cutter (a bit of the parent caught in the box, a
    // part of the limb that leaves it) are left out and their volume reported: reuniting them
    // means a union along coplanar cutter faces, which rounding to doubles can make touch itself.
    auto owner_is_child = [&](const Mesh& comp) {
      int yes = 0;
      for (int i = 0; i < comp.V.rows(); ++i) {
        const int k = index.nearest(comp.V.row(i).transpose()).first;
        if (k >= 0 && in_subtree(vertex_piece[k], c.child)) ++yes;
      }
      return 2 * yes > comp.V.rows();
    };
    Mesh a, b;
    double best_child = 0;
    for (auto& comp : split_components(*child)) {
      const double v = std::abs(mass_properties(comp.V, comp.F).volume);
      if (v < o.sliver_volume) continue;
      if (owner_is_child(comp) && v > best_child) {
        if (dropped_volume && best_child > 0) *dropped_volume += best_child;
        best_child = v;
        a = comp;
      } else if (dropped_volume) {
        *dropped_volume += v;
      }
    }
    for (auto& comp : split_components(*rest)) {
      const double v = std::abs(mass_properties(comp.V, comp.F).volume);
      if (v < o.sliver_volume) continue;
      if (!owner_is_child(comp))
        append_mesh(b, comp);
      else if (dropped_volume)
        *dropped_volume += v;
    }
    if (a.F.rows() == 0 || b.F.rows() == 0) {
      if (failed_cut) *failed_cut = static_cast<int>(&c - cuts.data());
      return bad_input("", a.F.rows() == 0 ? "a cut left its part empty" : "a cut left the part it was cut from empty");
    }
    trace(o.trace, "cut %d from %d: child %ld rest %ld -> child %ld parent %ld", c.child, c.parent,
          (long)child->F.rows(), (long)rest->F.rows(), (long)a.F.rows(), (long)b.F.rows());
    pieces[c.child] = std::move(a);
    pieces[c.parent] = std::move(b);
  }
  return pieces;
}

}  // namespace chimera
