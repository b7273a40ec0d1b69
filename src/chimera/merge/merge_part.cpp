// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/merge_part.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include "chimera/core/geometry.hpp"
#include "chimera/core/similarity.hpp"
#include "chimera/merge/surface_merge.hpp"

namespace chimera {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// "arm.L" -> ".L"; "" for a label without a side.
std::string side_of(const std::string& label) {
  const auto dot = label.rfind('.');
  return dot == std::string::npos ? "" : label.substr(dot);
}

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

double body_size(const Mesh& m) {
  if (m.num_vertices() == 0) return 0.0;
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
}

// Donor parts of the subtree, renumbered into the removed part's own vertex, face and joint
// indices (remove_part keeps only their union).
std::vector<Part> subtree_parts(const RiggedModel& donor, const Part& subtree, const RemovedPart& r) {
  std::vector<int> vmap(donor.mesh.num_vertices(), -1), fmap(donor.mesh.num_faces(), -1),
      jmap(donor.skeleton.size(), -1);
  for (int i = 0; i < static_cast<int>(r.part_to_model.size()); ++i) vmap[r.part_to_model[i]] = i;
  for (int i = 0; i < static_cast<int>(r.part_joints.size()); ++i) jmap[r.part_joints[i]] = i;
  const std::vector<int> faces = sorted(subtree.faces);
  for (int i = 0; i < static_cast<int>(faces.size()); ++i) fmap[faces[i]] = i;
  const std::set<int> in_faces(faces.begin(), faces.end());
  std::vector<Part> out;
  for (const Part& p : donor.meta.parts) {
    if (p.faces.empty() || !in_faces.count(p.faces[0])) continue;
    out.push_back(renumber_part(p, vmap, fmap, jmap));
  }
  // The subtree's root part first: the merged model gives it the seam.
  std::stable_partition(out.begin(), out.end(), [&](const Part& p) { return p.label == subtree.label; });
  return out;
}

// Parts remove_part left without faces (the rest of a removed subtree) go.
void drop_empty_parts(Metadata& meta) {
  meta.parts.erase(std::remove_if(meta.parts.begin(), meta.parts.end(), [](const Part& p) { return p.faces.empty(); }),
                   meta.parts.end());
}

Eigen::Vector3d joint_position(const Skeleton& s, int j) { return rest_global_transforms(s)[j].block<3, 1>(0, 3); }

Error with_file(Error e, const std::string& file) {
  if (e.file.empty()) e.file = file;
  return e;
}

}  // namespace

std::vector<int> find_parts(const Metadata& meta, const std::string& name) {
  std::vector<int> exact, family;
  for (int i = 0; i < static_cast<int>(meta.parts.size()); ++i) {
    const std::string& l = meta.parts[i].label;
    if (l == name) exact.push_back(i);
    if (l.size() > name.size() + 1 && l.compare(0, name.size(), name) == 0 && l[name.size()] == '.' &&
        l.find('.', name.size() + 1) == std::string::npos)
      family.push_back(i);
  }
  return exact.empty() ? family : exact;
}

std::string part_labels(const Metadata& meta) {
  std::vector<std::string> seen;
  for (const Part& p : meta.parts)
    if (std::find(seen.begin(), seen.end(), p.label) == seen.end()) seen.push_back(p.label);
  std::string s;
  for (const auto& l : seen) s += (s.empty() ? "" : ", ") + l;
  return s.empty() ? "none" : s;
}

Part part_subtree(const RiggedModel& m, int p) {
  const Part& top = m.meta.parts[p];
  const int nj = m.skeleton.size();
  std::vector<char> below(nj, 0);
  for (int j : top.joints)
    if (j >= 0 && j < nj) below[j] = 1;
  for (int j = 0; j < nj; ++j)
    if (m.skeleton.joints[j].parent >= 0 && below[m.skeleton.joints[j].parent]) below[j] = 1;
  Part out;
  out.label = top.label;
  std::map<std::vector<int>, std::pair<int, std::vector<int>>> loops;  // sorted loop -> (count, loop)
  std::vector<std::vector<int>> order;
  for (int q = 0; q < static_cast<int>(m.meta.parts.size()); ++q) {
    const Part& part = m.meta.parts[q];
    bool in = q == p;
    if (!in && !part.joints.empty()) {
      const int first = *std::min_element(part.joints.begin(), part.joints.end());
      in = first >= 0 && first < nj && below[first] && !top.joints.empty();
    }
    if (!in) continue;
    out.faces.insert(out.faces.end(), part.faces.begin(), part.faces.end());
    for (int j : part.joints)
      if (j >= 0 && j < nj) out.joints.push_back(j);
    for (const auto& l : part.boundary_loops) {
      auto key = sorted(l);
      auto [it, fresh] = loops.emplace(key, std::make_pair(0, l));
      if (fresh) order.push_back(key);
      ++it->second.first;
    }
  }
  std::sort(out.joints.begin(), out.joints.end());
  out.joints.erase(std::unique(out.joints.begin(), out.joints.end()), out.joints.end());
  for (const auto& key : order)
    if (loops[key].first == 1) out.boundary_loops.push_back(loops[key].second);
  return out;
}

namespace {

// The seam joins the merged part (parts[top] of M), whose loop becomes main's side of it: the
// parts still partition the surface along simple loops, ready for the next exchange.
void join_seam_to_part(RiggedModel& M, int top, const SurfaceMerge& surface, const std::vector<int>& part_loop) {
  if (top >= static_cast<int>(M.meta.parts.size())) return;
  Part& p = M.meta.parts[top];
  p.faces.insert(p.faces.end(), surface.seam_faces.begin(), surface.seam_faces.end());
  std::vector<int> mapped;
  for (int v : part_loop) mapped.push_back(surface.part_to_merged[v]);
  const std::vector<int> key = sorted(mapped);
  p.boundary_loops.erase(std::remove_if(p.boundary_loops.begin(), p.boundary_loops.end(),
                                        [&](const std::vector<int>& l) { return sorted(l) == key; }),
                         p.boundary_loops.end());
  std::vector<int> own;
  for (int v : surface.main_loop) own.push_back(surface.main_to_merged[v]);
  std::reverse(own.begin(), own.end());
  p.boundary_loops.insert(p.boundary_loops.begin(), std::move(own));
}

// The outward normal at a sided insert's site, made the mirror image of the other side's: the
// hit face's normal averaged with the mirrored normal of the face the mirrored ray hits on main
// (before either side was inserted). Only for a pair inserted in one call: a side inserted
// alone may face one already there. A body symmetric about x = 0 but triangulated differently
// on its two sides (a coarse game mesh) otherwise tilts a pair of inserted arms apart by 20
// degrees. Unchanged when the joint is off the plane or the mirrored ray finds no surface.
Eigen::Vector3d mirror_consistent_normal(const RiggedModel& main, const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& dir, const Eigen::Vector3d& normal) {
  const Box box = bounding_box(main.mesh.V);
  if (std::abs(origin.x()) > 0.01 * box.diagonal()) return normal;
  const Eigen::Vector3d flip(-1, 1, 1);
  auto other = attach_site(main.mesh, origin.cwiseProduct(flip), dir.cwiseProduct(flip));
  if (!other) return normal;
  const Eigen::Vector3d n = normal + other->normal.cwiseProduct(flip);
  return n.norm() > 1e-9 ? Eigen::Vector3d(n.normalized()) : normal;
}

// Where a part inserted at joint `at` of `current` attaches: sideways for a sided part, by its
// own side (+X is the character's left), otherwise the way the part left its donor's body (the
// frames being shared); a pair's two sites get mirror-image normals.
Result<AttachSite> insert_site(const RiggedModel& main, const RiggedModel& current, int at, const std::string& side,
                               const Eigen::Vector3d& part_normal, bool pair) {
  Eigen::Vector3d dir = part_normal;
  if (side == ".L") dir = Eigen::Vector3d::UnitX();
  if (side == ".R") dir = -Eigen::Vector3d::UnitX();
  const Eigen::Vector3d origin = joint_position(current.skeleton, at);
  auto s = attach_site(current.mesh, origin, dir);
  if (!s) return s.error();
  if (pair) s->normal = mirror_consistent_normal(main, origin, dir, s->normal);
  return s;
}

// The user's move (PartMergeOptions::user_scale, user_euler_deg, user_translation) after the
// automatic placement, about the placed loop's centroid, mirrored for a right-side part.
Similarity with_user_move(const PartMergeOptions& opts, const std::string& side, const LoopFrame& part_frame,
                          const Similarity& placement) {
  Eigen::Vector3d euler = opts.user_euler_deg, t = opts.user_translation;
  if (side == ".R") {
    euler.y() = -euler.y();
    euler.z() = -euler.z();
    t.x() = -t.x();
  }
  return user_similarity(opts.user_scale, euler, t, placement(part_frame.centroid)) * placement;
}

// Whether the parts include a left (.L) and a right (.R) one.
bool has_both_sides(const std::vector<Part>& parts) {
  bool left = false, right = false;
  for (const Part& p : parts) left |= side_of(p.label) == ".L", right |= side_of(p.label) == ".R";
  return left && right;
}

}  // namespace

Result<PartMergeResult> merge_part(const RiggedModel& main, const RiggedModel& donor, const std::string& part,
                                   const PartMergeOptions& opts) {
  const std::string& mf = opts.main_file;
  const std::string& pf = opts.part_file;
  if (!main.rigged()) return bad_input(mf, "the main model has no skeleton");
  if (!donor.rigged()) return bad_input(pf, "the part's model has no skeleton");
  if (donor.meta.parts.empty()) return bad_input(pf, "the model has no parts (ingest it into a repository first)");
  const std::vector<int> donor_parts = find_parts(donor.meta, part);
  if (donor_parts.empty())
    return bad_input(pf, "no part labelled '" + part + "' (parts: " + part_labels(donor.meta) + ")");
  const bool insert = !opts.at_joint.empty();
  if (insert && !opts.onto.empty()) return bad_input(mf, "--onto and --at exclude each other");

  PartMergeResult out;
  RiggedModel current = main;
  // Copies, so that the index list does not shift under us.
  std::vector<Part> donor_tops;
  for (int d : donor_parts) donor_tops.push_back(donor.meta.parts[d]);
  // Both sides in one call (a family): their sites are made mirror images of each other.
  const bool pair = has_both_sides(donor_tops);

  for (size_t k = 0; k < donor_parts.size(); ++k) {
    PartMergeStep step;
    const std::string donor_label = donor_tops[k].label;
    const std::string side = side_of(donor_label);
    step.part_label = donor_label;

    // The donor's part, cut out.
    auto t0 = Clock::now();
    const Part sub = part_subtree(donor, donor_parts[k]);
    auto cut = remove_part(donor, sub);
    if (!cut) return with_file(cut.error(), pf);
    if (cut->part_loops.empty()) return bad_input(pf, "part '" + donor_label + "' has no boundary");
    if (cut->part_loops.size() > 1)
      return bad_input(pf, "part '" + donor_label + "' meets the rest of its model along " +
                               std::to_string(cut->part_loops.size()) + " loops; a merge needs one");
    RiggedModel piece = std::move(cut->part);
    piece.meta.parts = subtree_parts(donor, sub, *cut);
    const std::vector<int> part_loop = cut->part_loops[0];
    if (piece.weights.rows() != piece.mesh.num_vertices())
      return bad_input(pf, "part '" + donor_label + "' has no joints of its own");
    step.part_vertices = piece.mesh.num_vertices();
    step.part_faces = piece.mesh.num_faces();
    step.part_joints = piece.skeleton.size();

    // Main's side: its own part removed (replace), or just its joint found (insert).
    RiggedModel rest;
    std::vector<int> main_loop;
    LoopFrame part_frame = loop_frame(piece.mesh, part_loop);
    Similarity placement;
    AttachSite site;
    int at = -1;
    if (!insert) {
      std::string onto = opts.onto.empty() ? donor_label : opts.onto;
      std::vector<int> targets = find_parts(current.meta, onto);
      if (targets.size() > 1 && !side.empty()) {
        // A family: the same side as the donor's part.
        std::vector<int> same;
        for (int t : targets)
          if (side_of(current.meta.parts[t].label) == side) same.push_back(t);
        targets = same;
      }
      if (targets.empty())
        return bad_input(mf, "no part labelled '" + onto + "' to replace (parts: " + part_labels(current.meta) +
                                 "); use --at JOINT to insert instead");
      const int mp = targets[0];
      step.onto_label = current.meta.parts[mp].label;
      const Part msub = part_subtree(current, mp);
      step.removed_main_faces = static_cast<int>(msub.faces.size());
      auto mcut = remove_part(current, msub);
      if (!mcut) return with_file(mcut.error(), mf);
      if (mcut->rest_loops.size() != 1)
        return bad_input(mf, "part '" + step.onto_label + "' meets the rest along " +
                                 std::to_string(mcut->rest_loops.size()) + " loops; a merge needs one");
      rest = std::move(mcut->rest);
      drop_empty_parts(rest.meta);
      main_loop = mcut->rest_loops[0];
      step.remove_ms = ms_since(t0);
      t0 = Clock::now();
      placement = place_on_loop(part_frame, loop_frame(rest.mesh, main_loop), opts.place);
    } else {
      step.remove_ms = ms_since(t0);
      t0 = Clock::now();
      at = current.skeleton.find(opts.at_joint);
      if (at < 0) {
        std::string names;
        for (const Joint& j : current.skeleton.joints) names += (names.empty() ? "" : ", ") + j.name;
        return bad_input(mf, "no joint named '" + opts.at_joint + "' (joints: " + names + ")");
      }
      step.at_joint = opts.at_joint;
      auto s = insert_site(main, current, at, side, part_frame.normal, pair);
      if (!s) return with_file(s.error(), mf);
      site = *s;
      // Against the original main, so both sides of a pair get the same scale.
      const double ds = body_size(donor.mesh), ms = body_size(main.mesh);
      const double scale = opts.scale_to_body && ds > 0 && ms > 0 ? ms / ds : 1.0;
      placement = place_at_site(part_frame, site, scale, opts.lift);
    }
    placement = with_user_move(opts, side, part_frame, placement);
    transform_model(piece, placement.s, placement.R, placement.t);
    step.placement = placement;
    step.place_ms = ms_since(t0);

    if (insert) {
      t0 = Clock::now();
      MatrixX3d outline(part_loop.size(), 3);
      for (size_t i = 0; i < part_loop.size(); ++i) outline.row(i) = piece.mesh.V.row(part_loop[i]);
      auto hole = open_hole(current, site, outline, opts.hole);
      if (!hole) return with_file(hole.error(), mf);
      step.removed_main_faces = static_cast<int>(hole->removed_faces.size());
      rest = std::move(hole->model);
      main_loop = hole->loop;
      step.hole_ms = ms_since(t0);
    }
    step.main_loop_vertices = static_cast<int>(main_loop.size());
    step.part_loop_vertices = static_cast<int>(part_loop.size());

    if (opts.compare_naive) {
      t0 = Clock::now();
      auto naive = naive_zip(rest.mesh, main_loop, piece.mesh, part_loop, opts.merge.surface);
      if (naive) {
        step.naive_compared = true;
        step.naive_seam = naive->quality;
        step.naive_intersections = naive->seam_intersections;
      }
      step.naive_ms = ms_since(t0);
    }

    MergeOptions mo = opts.merge;
    if (insert) mo.skeleton.at_joint = at;
    auto merged = merge_models(rest, main_loop, piece, part_loop, mo);
    if (!merged) return with_file(merged.error(), pf);
    MergeResult& r = *merged;
    step.report = r.report;
    step.seam = r.surface.quality;
    step.refined = r.surface.refined;
    step.smoothed = r.surface.smoothed;
    step.warped = r.surface.warped;
    step.max_band = r.surface.max_band;
    if (r.skeleton.attach_joint >= 0) step.attach_joint = r.model.skeleton.joints[r.skeleton.attach_joint].name;
    step.split_bone = r.skeleton.inserted_joint >= 0;

    RiggedModel& M = r.model;
    join_seam_to_part(M, static_cast<int>(rest.meta.parts.size()), r.surface, part_loop);
    current = std::move(M);
    out.steps.push_back(std::move(step));
  }
  out.model = std::move(current);
  return out;
}

}  // namespace chimera
