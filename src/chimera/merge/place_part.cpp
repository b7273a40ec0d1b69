// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/place_part.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "chimera/core/ray_triangle.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/merge/boundary_plane.hpp"
#include "chimera/merge/merge_models.hpp"

namespace chimera {

using Vec3 = Eigen::Vector3d;

Similarity Similarity::mirrored_x() const {
  const Eigen::Matrix3d M = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  return {s, M * R * M, M * t};
}

Similarity user_similarity(double s, const Vec3& euler_deg, const Vec3& t, const Vec3& pivot) {
  const Vec3 a = euler_deg * (M_PI / 180.0);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(a.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(a.y(), Vec3::UnitY()) *
                             Eigen::AngleAxisd(a.x(), Vec3::UnitX()))
                                .toRotationMatrix();
  return {s, R, pivot - s * (R * pivot) + t};
}

namespace {

// Crossing-number test of 2D point (x, y) against polygon P.
bool inside_polygon(const std::vector<Eigen::Vector2d>& P, const Eigen::Vector2d& q) {
  bool in = false;
  for (size_t i = 0, j = P.size() - 1; i < P.size(); j = i++) {
    const Eigen::Vector2d &a = P[i], &b = P[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

}  // namespace

LoopFrame loop_frame(const Mesh& mesh, const std::vector<int>& loop_in) {
  LoopFrame fr;
  const std::vector<int> loop = orient_loop_like_boundary(mesh.F, loop_in);
  if (loop.empty()) return fr;
  const BoundaryPlane plane = fit_boundary_plane(mesh.V, loop);
  fr.centroid = plane.centroid;
  fr.normal = plane.normal;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double r2 = 0;
  for (int v : loop) {
    const Vec3 d = mesh.V.row(v).transpose() - fr.centroid;
    const Vec3 in_plane = d - d.dot(fr.normal) * fr.normal;
    C += in_plane * in_plane.transpose();
    r2 += d.squaredNorm();
  }
  fr.radius = std::sqrt(r2 / loop.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  // Eigenvalues ascending: [0] is ~0 (the normal), [2] the principal axis.
  fr.axis = es.eigenvectors().col(2).normalized();
  const double lo = std::max(es.eigenvalues()(1), 0.0), hi = std::max(es.eigenvalues()(2), 0.0);
  fr.anisotropy = lo > 0 ? std::sqrt(hi / lo) : (hi > 0 ? std::numeric_limits<double>::infinity() : 1.0);
  return fr;
}

Similarity place_on_loop(const LoopFrame& part, const LoopFrame& main, const PlaceOptions& opts) {
  const Vec3 target = -main.normal;
  Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(part.normal, target).toRotationMatrix();
  if (part.anisotropy >= opts.min_anisotropy && main.anisotropy >= opts.min_anisotropy) {
    const Vec3 a = R * part.axis;
    Vec3 b = main.axis - main.axis.dot(target) * target;
    if (a.dot(b) < 0) b = -b;
    const double angle = std::atan2(a.cross(b).dot(target), a.dot(b));
    if (std::abs(angle) <= opts.max_twist_deg * M_PI / 180.0) R = Eigen::AngleAxisd(angle, target).toRotationMatrix() * R;
  }
  const double s = part.radius > 0 && main.radius > 0 ? main.radius / part.radius : 1.0;
  return {s, R, main.centroid - s * (R * part.centroid)};
}

Similarity place_at_site(const LoopFrame& part, const AttachSite& site, double scale, double lift) {
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(part.normal, site.normal).toRotationMatrix();
  const Vec3 at = site.point + lift * scale * part.radius * site.normal;
  return {scale, R, at - scale * (R * part.centroid)};
}

Result<AttachSite> attach_site(const Mesh& main, const Vec3& origin, const Vec3& dir_in) {
  if (!(dir_in.norm() > 0) || !dir_in.allFinite()) return bad_input("", "attach site: the search direction is zero");
  const Vec3 d = dir_in.normalized();
  AttachSite best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int f = 0; f < main.num_faces(); ++f) {
    const Vec3 a = main.V.row(main.F(f, 0)), b = main.V.row(main.F(f, 1)), c = main.V.row(main.F(f, 2));
    const auto hit = ray_triangle_intersection(origin, d, a, b, c);
    if (!hit || hit->t >= best.distance) continue;
    const Vec3 n = (b - a).cross(c - a);
    if (n.dot(d) <= 0) continue;  // entering the surface
    best.distance = hit->t;
    best.face = f;
    best.point = origin + hit->t * d;
    best.normal = n.normalized();
  }
  if (best.face < 0) return bad_input("", "attach site: no surface found from the joint in that direction");
  return best;
}

Result<OpenedHole> open_hole(const RiggedModel& main, const AttachSite& site, const MatrixX3d& outline,
                             const HoleOptions& opts) {
  const Mesh& m = main.mesh;
  const int nf = m.num_faces(), nv = m.num_vertices();
  if (site.face < 0 || site.face >= nf) return bad_input("", "open hole: the attach face is out of range");
  if (outline.rows() < 3) return bad_input("", "open hole: the part loop has fewer than 3 vertices");

  // The footprint on the tangent plane at the site.
  const Vec3 n = site.normal.normalized();
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  std::vector<Eigen::Vector2d> poly;
  double r2 = 0;
  for (int k = 0; k < outline.rows(); ++k) {
    const Vec3 d = outline.row(k).transpose() - site.point;
    poly.emplace_back(opts.footprint_scale * d.dot(u), opts.footprint_scale * d.dot(w));
    r2 += poly.back().squaredNorm();
  }
  const double radius = std::sqrt(r2 / poly.size());
  auto inside_point = [&](const Vec3& x) {
    const Vec3 c = x - site.point;
    return std::abs(c.dot(n)) <= opts.slab * radius && inside_polygon(poly, Eigen::Vector2d(c.dot(u), c.dot(w)));
  };
  // The centroid or a corner inside: on a mesh coarse next to the part's loop, the faces the
  // footprint only partly covers still go, so the hole is not a single triangle.
  auto inside = [&](int f) {
    const Vec3 a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    return inside_point((a + b + c) / 3.0) || inside_point(a) || inside_point(b) || inside_point(c);
  };

  // Edge -> faces and vertex -> faces.
  std::unordered_map<std::uint64_t, std::vector<int>> edge_faces;
  edge_faces.reserve(3 * nf);
  std::vector<std::vector<int>> vertex_faces(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      edge_faces[edge_key(m.F(f, k), m.F(f, (k + 1) % 3))].push_back(f);
      vertex_faces[m.F(f, k)].push_back(f);
    }
  auto for_neighbours = [&](int f, auto&& fn) {
    for (int k = 0; k < 3; ++k)
      for (int g : edge_faces[edge_key(m.F(f, k), m.F(f, (k + 1) % 3))])
        if (g != f) fn(g);
  };

  std::vector<char> in(nf, 0);
  {
    std::vector<int> stack{site.face};
    in[site.face] = 1;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for_neighbours(f, [&](int g) {
        if (!in[g] && inside(g)) {
          in[g] = 1;
          stack.push_back(g);
        }
      });
    }
  }

  bool disk = false;
  for (int pass = 0; pass <= opts.max_repairs && !disk; ++pass) {
    // Fill: every component of the complement but the largest joins the patch.
    std::vector<int> comp(nf, -1), sizes;
    for (int f = 0; f < nf; ++f) {
      if (in[f] || comp[f] >= 0) continue;
      const int id = static_cast<int>(sizes.size());
      sizes.push_back(0);
      std::vector<int> stack{f};
      comp[f] = id;
      while (!stack.empty()) {
        const int g = stack.back();
        stack.pop_back();
        ++sizes[id];
        for_neighbours(g, [&](int h) {
          if (!in[h] && comp[h] < 0) {
            comp[h] = id;
            stack.push_back(h);
          }
        });
      }
    }
    if (sizes.empty()) return bad_input("", "open hole: the part's footprint covers the whole main surface");
    const int keep = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    for (int f = 0; f < nf; ++f)
      if (!in[f] && comp[f] != keep) in[f] = 1;

    // A vertex the hole's boundary passes more than once pinches the loop: take its whole fan.
    std::vector<int> boundary_count(nv, 0);
    int patch_faces = 0;
    for (int f = 0; f < nf; ++f) {
      if (!in[f]) continue;
      ++patch_faces;
      for (int k = 0; k < 3; ++k) {
        const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
        bool shared = false;
        for (int g : edge_faces[edge_key(a, b)])
          if (g != f && in[g]) shared = true;
        if (!shared) ++boundary_count[a], ++boundary_count[b];
      }
    }
    std::vector<int> grow;
    for (int v = 0; v < nv; ++v)
      if (boundary_count[v] > 2) grow.push_back(v);
    if (grow.empty()) {
      // One loop and Euler characteristic 1: a disk.
      std::vector<int> faces;
      for (int f = 0; f < nf; ++f)
        if (in[f]) faces.push_back(f);
      MatrixX3i PF(faces.size(), 3);
      for (size_t i = 0; i < faces.size(); ++i) PF.row(i) = m.F.row(faces[i]);
      const TopologyReport t = analyze_topology(PF, nv);
      const auto loops = boundary_loops(PF, nv);
      if (loops.size() == 1 && t.vertices - t.edges + t.faces == 1) {
        disk = true;
        break;
      }
      // A handle inside the patch: widen it by a ring and try again.
      for (int f : faces)
        for (int k = 0; k < 3; ++k) grow.push_back(m.F(f, k));
    }
    (void)patch_faces;
    for (int v : grow)
      for (int f : vertex_faces[v]) in[f] = 1;
  }
  if (!disk) return bad_input("", "open hole: the surface at the attach site cannot be cut open along one simple loop");

  Part hole;
  hole.label = "(hole)";
  for (int f = 0; f < nf; ++f)
    if (in[f]) hole.faces.push_back(f);
  auto removed = remove_part(main, hole);
  if (!removed) return removed.error();
  if (removed->rest_loops.size() != 1) return bad_input("", "open hole: the cut has more than one loop");

  OpenedHole out;
  out.removed_faces = hole.faces;
  out.model = std::move(removed->rest);
  out.model_to_input = std::move(removed->rest_to_model);
  out.loop = orient_loop_like_boundary(out.model.mesh.F, removed->rest_loops[0]);
  for (size_t p = 0; p < main.meta.parts.size(); ++p) {
    const auto& faces = main.meta.parts[p].faces;
    if (std::find(faces.begin(), faces.end(), site.face) != faces.end()) out.host_part = static_cast<int>(p);
  }
  // remove_part keeps every part of another label, in order: the host keeps its index.
  if (out.host_part >= static_cast<int>(out.model.meta.parts.size())) out.host_part = -1;
  if (out.host_part >= 0) out.model.meta.parts[out.host_part].boundary_loops.push_back(out.loop);
  return out;
}

}  // namespace chimera
