// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/surface_merge.hpp"
#include "chimera/merge/warp_loop.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/merge/boundary_plane.hpp"

namespace chimera {

namespace {

using Vec3 = Eigen::Vector3d;

std::string fmt_num(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

// The loop with its mesh on the left, judged by the face that owns its first edge.
Result<std::vector<int>> orient_loop(const Mesh& m, std::vector<int> loop, const char* name) {
  const int k = static_cast<int>(loop.size());
  if (k < 3)
    return bad_input("", std::string(name) + " boundary loop has " + std::to_string(k) +
                             " vertices; a loop needs at least 3");
  for (int v : loop)
    if (v < 0 || v >= m.num_vertices())
      return bad_input("", std::string(name) + " boundary loop vertex " + std::to_string(v) + " is out of range");
  return orient_loop_like_boundary(m.F, std::move(loop));
}

struct IntersectionReport {
  int seam_pairs = 0;  // pairs with a changed face; example is the first
  std::pair<int, int> example{-1, -1};
};

struct AlignedBox {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void extend(const AlignedBox& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  bool overlaps(const AlignedBox& b) const { return (lo.array() <= b.hi.array()).all() && (b.lo.array() <= hi.array()).all(); }
  AlignedBox grown(double pad) const { return {lo.array() - pad, hi.array() + pad}; }
};

// The part as placed (shifted or warped) running into the main body, before the seam exists:
// the two meshes share no vertex yet, so any contact counts. Only the faces inside the other
// mesh's box are tested, pairwise across the two; pairs within one mesh existed before and are
// not ours. The error names the faces in the merged numbering (main's, then the part's).
Status check_part_contact(const Mesh& main, const Mesh& part) {
  auto boxes = [](const Mesh& m, std::vector<AlignedBox>& box) {
    AlignedBox all;
    box.assign(m.num_faces(), AlignedBox());
    for (int f = 0; f < m.num_faces(); ++f) {
      for (int k = 0; k < 3; ++k) box[f].extend(Vec3(m.V.row(m.F(f, k)).transpose()));
      all.extend(box[f]);
    }
    return all;
  };
  std::vector<AlignedBox> main_boxes, part_boxes;
  const AlignedBox main_box = boxes(main, main_boxes), part_box = boxes(part, part_boxes);
  std::vector<int> a, b;
  for (int f = 0; f < main.num_faces(); ++f)
    if (main_boxes[f].overlaps(part_box)) a.push_back(f);
  for (int f = 0; f < part.num_faces(); ++f)
    if (part_boxes[f].overlaps(main_box)) b.push_back(f);
  if (auto c = first_intersection_between(main, a, part, b))
    return bad_input("", "the part intersects the main body (faces " + std::to_string(c->first) + " and " +
                             std::to_string(main.num_faces() + c->second) + " of the merged mesh)");
  return {};
}

// Faces [nf_orig, #F) are the seam's. Intersections are looked for among the faces that changed
// (seam faces and faces with a moved vertex), their full vertex fans (so CGAL sees them as
// manifold) and whatever lies near them; a pair counts when it holds a changed face. Main against
// the part was tested once before (check_part_contact).
IntersectionReport find_intersections(const Mesh& m, int nf_orig, const std::vector<int>& moved) {
  const int nf = m.num_faces(), nv = m.num_vertices();
  std::vector<char> moved_v(nv, 0), changed(nf, 0), pick(nf, 0), fan_v(nv, 0);
  for (int v : moved) moved_v[v] = 1;
  std::vector<AlignedBox> box(nf);
  AlignedBox changed_box;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) box[f].extend(Vec3(m.V.row(m.F(f, k)).transpose()));
    changed[f] = f >= nf_orig || moved_v[m.F(f, 0)] || moved_v[m.F(f, 1)] || moved_v[m.F(f, 2)];
    if (changed[f]) {
      changed_box.extend(box[f]);
      for (int k = 0; k < 3; ++k) fan_v[m.F(f, k)] = 1;
    }
  }
  const AlignedBox near = changed_box.grown(0.01 * (changed_box.hi - changed_box.lo).norm());
  for (int f = 0; f < nf; ++f) {
    const bool in_fan = fan_v[m.F(f, 0)] || fan_v[m.F(f, 1)] || fan_v[m.F(f, 2)];
    pick[f] = changed[f] || in_fan || box[f].overlaps(near);
  }
  std::vector<int> faces, vmap(nv, -1);
  for (int f = 0; f < nf; ++f)
    if (pick[f]) faces.push_back(f);
  int count = 0;
  for (int f : faces)
    for (int k = 0; k < 3; ++k)
      if (vmap[m.F(f, k)] < 0) vmap[m.F(f, k)] = count++;
  MatrixX3d V(count, 3);
  for (int v = 0; v < nv; ++v)
    if (vmap[v] >= 0) V.row(vmap[v]) = m.V.row(v);
  MatrixX3i F(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) F(i, k) = vmap[m.F(faces[i], k)];

  IntersectionReport r;
  // Pairs of unchanged faces may exist (an input that intersects itself), so a limit could stop
  // before the first pair that counts: the whole neighbourhood is tested, which on these few
  // thousand faces costs less than CGAL's edited-faces variant.
  for (auto [a, b] : self_intersecting_faces(V, F)) {
    const int fa = faces[a], fb = faces[b];
    if (changed[fa] || changed[fb]) {
      ++r.seam_pairs;
      if (r.seam_pairs == 1) r.example = {fa, fb};
    }
  }
  return r;
}

// Gives the corners of the seam faces and of every moved vertex the normal of the final surface,
// so shading follows the new geometry; other corners keep their (possibly creased) normals.
void update_normals(Mesh& m, const std::vector<int>& seam_faces, const std::vector<int>& moved) {
  if (!m.has_normals()) return;
  const int nv = m.num_vertices();
  std::vector<char> seam(m.num_faces(), 0), is_moved(nv, 0), affected(nv, 0);
  for (int f : seam_faces) {
    seam[f] = 1;
    for (int k = 0; k < 3; ++k) affected[m.F(f, k)] = 1;
  }
  for (int v : moved) affected[v] = is_moved[v] = 1;
  std::vector<Vec3> sum(nv, Vec3::Zero());
  for (int f = 0; f < m.num_faces(); ++f) {
    const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
    if (!affected[a] && !affected[b] && !affected[c]) continue;
    const Vec3 n = (m.V.row(b) - m.V.row(a)).transpose().cross((m.V.row(c) - m.V.row(a)).transpose());
    for (int v : {a, b, c})
      if (affected[v]) sum[v] += n;
  }
  std::vector<int> id(nv, -1);
  std::vector<Vec3> extra;
  const int base = static_cast<int>(m.N.rows());
  for (int v = 0; v < nv; ++v)
    if (affected[v]) {
      id[v] = base + static_cast<int>(extra.size());
      extra.push_back(sum[v].norm() > 0 ? Vec3(sum[v].normalized()) : Vec3::UnitY());
    }
  MatrixX3d N(base + extra.size(), 3);
  N.topRows(base) = m.N;
  for (size_t i = 0; i < extra.size(); ++i) N.row(base + i) = extra[i].transpose();
  m.N = N;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = m.F(f, k);
      if (affected[v] && (seam[f] || is_moved[v])) m.FN(f, k) = id[v];
    }
}

int corner_of(const MatrixX3i& F, int f, int v) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) == v) return k;
  return 0;
}

// Slivers first: the larger smallest angle wins unless both are at least 10 degrees, then the
// lower mean E_r.
bool better_seam(const SeamQuality& a, const SeamQuality& b) {
  if (a.min_angle_deg < 10.0 || b.min_angle_deg < 10.0) return a.min_angle_deg > b.min_angle_deg;
  return a.mean_regularity < b.mean_regularity;
}

// Bridges main's loop to the part as given (already shifted or warped; `warped` lists the merged
// vertices the warp moved, already tested, reported with the smoothed ones), then refines and
// smooths with fallbacks.
Result<SurfaceMerge> bridge_and_refine(const Mesh& main, const std::vector<int>& mloop, const Mesh& moved_part,
                                       const std::vector<int>& ploop, const SurfaceMergeOptions& opts, bool naive,
                                       SurfaceMerge out, const std::vector<int>& warped);

Result<SurfaceMerge> merge_impl(const Mesh& main, const std::vector<int>& main_loop_in, const Mesh& part,
                                const std::vector<int>& part_loop_in, const SurfaceMergeOptions& opts, bool naive) {
  if (auto e = validate_mesh(main); !e.empty()) return bad_input("", "main mesh: " + e);
  if (auto e = validate_mesh(part); !e.empty()) return bad_input("", "part mesh: " + e);
  auto ml = orient_loop(main, main_loop_in, "main");
  if (!ml) return ml.error();
  auto pl = orient_loop(part, part_loop_in, "part");
  if (!pl) return pl.error();
  const std::vector<int>& mloop = *ml;
  const std::vector<int>& ploop = *pl;

  const BoundaryPlane mp = fit_boundary_plane(main.V, mloop);
  const BoundaryPlane pp = fit_boundary_plane(part.V, ploop);
  const double distance = (mp.centroid - pp.centroid).norm();
  const double diameter = std::max(mp.diameter, pp.diameter);
  if (distance > opts.max_distance * diameter)
    return bad_input("", "boundary loops are too far apart: their centroids are " + fmt_num(distance) +
                             " apart, more than " + fmt_num(opts.max_distance) + " x the larger loop diameter " +
                             fmt_num(diameter));

  SurfaceMerge out;
  out.main_loop = mloop;
  out.part_loop = ploop;
  out.part_shift = gap_shift(pp, mp, opts.gap * 0.5 * (mp.mean_edge_length + pp.mean_edge_length));
  Mesh shifted_part = part;
  shifted_part.V.rowwise() += out.part_shift.transpose();
  // A part running into main is that whatever the seam.
  if (opts.check_intersections)
    if (Status s = check_part_contact(main, shifted_part); !s) return s.error();
  auto plain = bridge_and_refine(main, mloop, shifted_part, ploop, opts, naive, out, {});
  // A seam without slivers needs no warp; without refinement and smoothing the caller asked for
  // the bridge as placed: no warp either.
  if (naive || !opts.warp || !(opts.refine || opts.smooth) ||
      (plain && plain->quality.min_angle_deg >= opts.warp_options.below_min_angle))
    return plain;

  MatrixX3d main_points(mloop.size(), 3);
  for (size_t i = 0; i < mloop.size(); ++i) main_points.row(i) = main.V.row(mloop[i]);
  const double mean_edge = 0.5 * (mp.mean_edge_length + pp.mean_edge_length);
  const LoopWarp warp =
      warp_loop(part.V, part.F, ploop, main_points, opts.gap * mean_edge * pp.normal, mean_edge, opts.warp_options);
  if (plain) plain->max_band = warp.max_band;
  if (!warp.applied) return plain;
  Mesh warped = part;
  for (size_t r = 0; r < warp.moved.size(); ++r) warped.V.row(warp.moved[r]) += warp.displacement.row(r);
  // The warp may fold the part onto itself or push it into main: tested here once (among the
  // faces it moved, and against main), so that each refinement level need only test the seam.
  std::vector<int> warped_faces;
  std::vector<char> mv(part.num_vertices(), 0);
  for (int v : warp.moved) mv[v] = 1;
  for (int f = 0; f < part.num_faces(); ++f)
    if (mv[part.F(f, 0)] || mv[part.F(f, 1)] || mv[part.F(f, 2)]) warped_faces.push_back(f);
  if (opts.check_intersections &&
      (!self_intersecting_faces(warped.V, warped.F, warped_faces, 1).empty() || !check_part_contact(main, warped)))
    return plain;
  std::vector<int> moved(warp.moved.size());
  for (size_t r = 0; r < warp.moved.size(); ++r) moved[r] = main.num_vertices() + warp.moved[r];
  auto r = bridge_and_refine(main, mloop, warped, ploop, opts, naive, out, moved);
  // A warp that fails is dropped, not reported: the unwarped result (or its error) stands.
  if (r && (!plain || better_seam(r->quality, plain->quality))) {
    r->warped = true;
    r->max_band = warp.max_band;
    return r;
  }
  return plain;
}

Result<SurfaceMerge> bridge_and_refine(const Mesh& main, const std::vector<int>& mloop, const Mesh& moved_part,
                                       const std::vector<int>& ploop, const SurfaceMergeOptions& opts, bool naive,
                                       SurfaceMerge out, const std::vector<int>& warped) {
  auto P = make_bridge_loop(main.V, main.F, mloop);
  if (!P) return bad_input("", "main " + P.error().message);
  auto Q = make_bridge_loop(moved_part.V, moved_part.F, ploop);
  if (!Q) return bad_input("", "part " + Q.error().message);
  auto bridge = naive ? naive_zip_bridge(*P, *Q, opts.bridge) : bridge_triangulation(*P, *Q, opts.bridge);
  if (!bridge) return bridge.error();

  const int nvm = main.num_vertices(), nfm = main.num_faces();
  const int m = P->size();
  Mesh merged = main;
  append_mesh(merged, moved_part);
  const int nf_orig = merged.num_faces();
  const int nb = static_cast<int>(bridge->triangles.size());
  {
    auto grow = [nb](auto& M) {
      using Mat = std::decay_t<decltype(M)>;
      Mat out(M.rows() + nb, M.cols());
      out.topRows(M.rows()) = M;
      M = out;
    };
    grow(merged.F);
    if (merged.has_uv()) grow(merged.FTC);
    if (merged.has_normals()) grow(merged.FN);
    if (merged.FM.size()) {
      Eigen::VectorXi fm(nf_orig + nb);
      fm.head(nf_orig) = merged.FM;
      merged.FM = fm;
    }
    auto merged_vertex = [&](int v) { return v < m ? mloop[v] : nvm + ploop[v - m]; };
    for (int t = 0; t < nb; ++t) {
      const auto& tri = bridge->triangles[t];
      const int f = nf_orig + t;
      for (int k = 0; k < 3; ++k) merged.F(f, k) = merged_vertex(tri[k]);
      // The face across the triangle's loop edge lends it material and corner attributes; the
      // apex on the other loop copies the corner of the loop vertex it is bridged from.
      const int adj = tri[0] < m ? P->edge_faces[tri[1]] : nfm + Q->edge_faces[tri[1] - m];
      const int c0 = corner_of(merged.F, adj, merged.F(f, 0)), c1 = corner_of(merged.F, adj, merged.F(f, 1));
      if (merged.has_uv()) merged.FTC.row(f) << merged.FTC(adj, c0), merged.FTC(adj, c1), merged.FTC(adj, c1);
      if (merged.has_normals()) merged.FN.row(f) << merged.FN(adj, c0), merged.FN(adj, c1), merged.FN(adj, c1);
      if (merged.FM.size()) merged.FM[f] = merged.FM[adj];
    }
  }
  std::vector<int> bridge_faces(nb);
  for (int t = 0; t < nb; ++t) bridge_faces[t] = nf_orig + t;

  // Most refined first; each fallback drops the step most likely to have folded the seam. Where
  // the bridge is a fan between loops of very different lengths (the centaur's 70 against 167),
  // refinement can fold it however little it splits, while smoothing still helps in smaller steps:
  // so smoothing alone is tried at the full step, then at 0.4 and 0.2 of it, before nothing.
  struct Level {
    bool refine, smooth;
    double step;  // scale of SeamSmoothingOptions::lambda and mu
  };
  // A warped band is about a gap wide while main's loop edges may be several times longer: there
  // refinement cannot shorten the loop edges it may not touch and only fans out needles from
  // their ends (1896 splits, most faces degenerate, on the centaur), so it is left out.
  std::vector<Level> levels;
  const bool refine_ok = opts.refine && warped.empty();
  if (!naive) {
    if (refine_ok && opts.smooth) levels.push_back({true, true, 1.0});
    if (refine_ok) levels.push_back({true, false, 1.0});
    if (opts.smooth)
      for (double step : {1.0, 0.4, 0.2}) levels.push_back({false, true, step});
  }
  levels.push_back({false, false, 1.0});

  IntersectionReport last;
  for (const auto& [refine, smooth, step] : levels) {
    Mesh mesh = merged;
    std::vector<int> seam = bridge_faces;
    SeamRefinement refinement;
    std::vector<int> moved;
    if (refine) refinement = refine_seam(mesh, seam, opts.smoothing);
    if (smooth) {
      SeamSmoothingOptions so = opts.smoothing;
      so.lambda *= step;
      so.mu *= step;
      moved = smooth_seam(mesh.V, mesh.F, seam, so);
    }
    IntersectionReport found;
    if (opts.check_intersections) {
      found = find_intersections(mesh, nf_orig, moved);
      if (found.seam_pairs > 0 && !naive) {
        last = found;
        continue;
      }
    }
    update_normals(mesh, seam, moved);
    out.quality = seam_quality(mesh.V, mesh.F, seam);
    out.mesh = std::move(mesh);
    out.seam_faces = std::move(seam);
    out.new_vertices = std::move(refinement.new_vertices);
    out.new_vertex_anchors = std::move(refinement.anchors);
    out.new_vertex_blend = std::move(refinement.blend);
    if (!warped.empty()) {
      moved.insert(moved.end(), warped.begin(), warped.end());
      std::sort(moved.begin(), moved.end());
      moved.erase(std::unique(moved.begin(), moved.end()), moved.end());
    }
    out.moved_vertices = std::move(moved);
    out.refined = refine;
    out.smoothed = smooth;
    out.seam_intersections = found.seam_pairs;
    out.bridge_cost = bridge->cost;
    out.bridge_triangles = nb;
    out.main_to_merged.resize(nvm);
    for (int v = 0; v < nvm; ++v) out.main_to_merged[v] = v;
    out.part_to_merged.resize(moved_part.num_vertices());
    for (int v = 0; v < moved_part.num_vertices(); ++v) out.part_to_merged[v] = nvm + v;
    return out;
  }
  return bad_input("", "the bridge self-intersects at the seam (faces " + std::to_string(last.example.first) +
                           " and " + std::to_string(last.example.second) + " of the merged mesh)");
}

}  // namespace

SeamQuality seam_quality(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  SeamQuality q;
  q.faces = static_cast<int>(faces.size());
  if (faces.empty()) return q;
  double min_angle = M_PI, sum = 0;
  for (int f : faces) {
    const Vec3 a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    auto angle = [](const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); };
    min_angle = std::min({min_angle, angle(b - a, c - a), angle(c - b, a - b), angle(a - c, b - c)});
    sum += triangle_regularity(a, b, c);
  }
  q.min_angle_deg = min_angle * 180.0 / M_PI;
  q.mean_regularity = sum / faces.size();
  return q;
}

Result<SurfaceMerge> surface_merge(const Mesh& main, const std::vector<int>& main_loop, const Mesh& part,
                                   const std::vector<int>& part_loop, const SurfaceMergeOptions& opts) {
  return merge_impl(main, main_loop, part, part_loop, opts, false);
}

Result<SurfaceMerge> naive_zip(const Mesh& main, const std::vector<int>& main_loop, const Mesh& part,
                               const std::vector<int>& part_loop, const SurfaceMergeOptions& opts) {
  return merge_impl(main, main_loop, part, part_loop, opts, true);
}

}  // namespace chimera
