// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/merge_models.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <tuple>

#include "chimera/core/topology.hpp"
#include "chimera/core/vertex_adjacency.hpp"

namespace chimera {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Carries main's and the part's weights (already in the merged joint space) into the merged mesh:
// their rows by the vertex maps, and each vertex the seam refinement created blended from its two
// anchors. Built row by row, in order: this runs on every merge.
SkinWeights carry_weights(const SkinWeights& Wm, const SkinWeights& Wp, const SurfaceMerge& sm, int nv, int nj) {
  // Source of each merged row: (0, v) main row v, (1, v) part row v, (2, i) new vertex i.
  std::vector<std::pair<int, int>> src(nv, {-1, -1});
  for (int v = 0; v < static_cast<int>(sm.main_to_merged.size()); ++v) src[sm.main_to_merged[v]] = {0, v};
  for (int v = 0; v < static_cast<int>(sm.part_to_merged.size()); ++v) src[sm.part_to_merged[v]] = {1, v};
  for (int i = 0; i < static_cast<int>(sm.new_vertices.size()); ++i) src[sm.new_vertices[i]] = {2, i};
  SkinWeights W(nv, nj);
  W.reserve(Wm.nonZeros() + Wp.nonZeros() + 8 * static_cast<Eigen::Index>(sm.new_vertices.size()));
  std::vector<std::pair<int, double>> row;
  auto append_row = [&](const SkinWeights& S, int r, double share) {
    for (SkinWeights::InnerIterator it(S, r); it; ++it) row.emplace_back(static_cast<int>(it.col()), share * it.value());
  };
  auto source_row = [&](int v, double share) {
    if (v < 0 || v >= nv) return;
    if (src[v].first == 0) append_row(Wm, src[v].second, share);
    if (src[v].first == 1) append_row(Wp, src[v].second, share);
  };
  for (int v = 0; v < nv; ++v) {
    row.clear();
    if (src[v].first == 2) {
      const int i = src[v].second;
      const double t = sm.new_vertex_blend[i];
      source_row(sm.new_vertex_anchors[i][0], 1.0 - t);
      source_row(sm.new_vertex_anchors[i][1], t);
      std::sort(row.begin(), row.end());
    } else {
      source_row(v, 1.0);
    }
    W.startVec(v);
    for (size_t k = 0; k < row.size(); ++k) {
      double w = row[k].second;
      while (k + 1 < row.size() && row[k + 1].first == row[k].first) w += row[++k].second;
      if (w > 0) W.insertBack(v, row[k].first) = w;
    }
  }
  W.finalize();
  return W;
}

// Per region vertex max_j |A - B|: the largest and the mean.
std::pair<double, double> region_difference(const SkinWeights& A, const SkinWeights& B, const std::vector<int>& region) {
  double mx = 0, sum = 0;
  for (int v : region) {
    double row = 0;
    const Eigen::SparseVector<double, Eigen::RowMajor> d = A.row(v) - B.row(v);
    for (Eigen::SparseVector<double, Eigen::RowMajor>::InnerIterator it(d); it; ++it) row = std::max(row, std::abs(it.value()));
    mx = std::max(mx, row);
    sum += row;
  }
  return {mx, region.empty() ? 0.0 : sum / region.size()};
}

// The seam's vertices are new, or moved by smoothing, and their carried weights only a blend of
// the loops': recompute them (and the rings around) whatever the dirty test says, together with
// the joints of the connecting bone and, as dirty_region does, the joints weighting the region or
// the ring just outside it.
void widen_to_seam(DirtyRegion& r, const MatrixX3i& F, const SkinWeights& W, const std::vector<int>& seeds,
                   const SkeletonMerge& sk, const DirtyRegionOptions& opts) {
  const int nv = static_cast<int>(W.rows());
  std::vector<int> start = r.dirty;
  start.insert(start.end(), seeds.begin(), seeds.end());
  const VertexAdjacency adj = vertex_adjacency(F, nv);
  r.region = k_ring(adj, start, std::max(opts.expand_rings, 0) + 1);
  // The last ring is the boundary: kept out of the region, but its joints are solved for.
  const std::vector<int> inner = k_ring(adj, start, std::max(opts.expand_rings, 0));
  std::vector<char> joint(W.cols(), 0);
  for (int j : r.joints) joint[j] = 1;
  for (int j : {sk.attach_joint, sk.end_joint, sk.inserted_joint})
    if (j >= 0) joint[j] = 1;
  if (opts.include_weighted_joints)
    for (int v : r.region)
      for (SkinWeights::InnerIterator it(W, v); it; ++it)
        if (it.value() > 0) joint[it.col()] = 1;
  r.region = inner;
  r.joints.clear();
  for (int j = 0; j < static_cast<int>(joint.size()); ++j)
    if (joint[j]) r.joints.push_back(j);
}

// main's materials, then the part's with their image indices shifted past main's images.
void merge_materials(const RiggedModel& main, const RiggedModel& part, RiggedModel& out) {
  out.materials = main.materials;
  out.images = main.images;
  const int shift = static_cast<int>(main.images.size());
  for (Material m : part.materials) {
    if (m.base_color_image >= 0) m.base_color_image += shift;
    out.materials.push_back(std::move(m));
  }
  out.images.insert(out.images.end(), part.images.begin(), part.images.end());
}


std::string source_name(const RiggedModel& m, const char* fallback) {
  if (!m.meta.name.empty()) return m.meta.name;
  if (!m.meta.source_file.empty()) return std::filesystem::path(m.meta.source_file).stem().string();
  return fallback;
}

// Joints without provenance came from the model itself: name it, so that the part's motion can be
// found again after later merges rename or move them.
void fill_provenance(Skeleton& merged, const Skeleton& from, const std::vector<int>& to_merged, const std::string& model) {
  for (int j = 0; j < from.size(); ++j) {
    Joint& jt = merged.joints[to_merged[j]];
    if (!jt.source_model.empty()) continue;
    jt.source_model = model;
    jt.source_joint = from.joints[j].name;
  }
}

// The motion animate replays on the part: its clips and the source clips both models already
// carry, in the merged joint space. A part root's keys are model-space (remove_part made them so);
// they are re-expressed in the attach joint's rest frame, and its translation keys dropped, since
// the part stays where it was attached and only turns as it did in its source. Main's bone that a
// new joint split has its translation keys shifted as skeleton_merge shifts main's clips.
std::vector<SourceClip> carry_source_clips(const RiggedModel& main, const RiggedModel& part, const std::string& part_name,
                                           const SkeletonMerge& sk) {
  std::vector<SourceClip> out;
  Eigen::Vector3d split_offset = Eigen::Vector3d::Zero();
  int split_main_end = -1;
  for (int j = 0; j < main.skeleton.size() && sk.split_end >= 0; ++j)
    if (sk.main_to_merged[j] == sk.split_end) {
      split_main_end = j;
      split_offset = main.skeleton.joints[j].rest.t - sk.skeleton.joints[sk.split_end].rest.t;
    }
  for (const SourceClip& sc : main.source_clips) {
    SourceClip c = sc;
    for (JointAnimation& ch : c.clip.channels) {
      if (ch.joint == split_main_end) {
        const bool cubic = ch.translation.interpolation == Interpolation::CubicSpline;
        for (size_t i = 0; i < ch.translation.values.size(); ++i)
          if (!cubic || i % 3 == 1) ch.translation.values[i] -= split_offset;
      }
      ch.joint = sk.main_to_merged[ch.joint];
    }
    out.push_back(std::move(c));
  }
  const Eigen::Quaterniond attach_r(
      rest_global_transforms(sk.skeleton)[sk.attach_joint].block<3, 3>(0, 0).normalized());
  auto add_part_clip = [&](const std::string& source, const Clip& clip) {
    SourceClip c{source, {clip.name, {}}};
    for (const JointAnimation& ch0 : clip.channels) {
      if (ch0.joint < 0 || ch0.joint >= part.skeleton.size()) continue;
      JointAnimation ch = ch0;
      if (part.skeleton.joints[ch0.joint].parent < 0) {
        ch.translation = {};
        for (auto& q : ch.rotation.values) q = attach_r.conjugate() * q;
      }
      ch.joint = sk.part_to_merged[ch0.joint];
      if (!ch.translation.empty() || !ch.rotation.empty() || !ch.scale.empty()) c.clip.channels.push_back(std::move(ch));
    }
    if (!c.clip.channels.empty()) out.push_back(std::move(c));
  };
  for (const Clip& c : part.clips) add_part_clip(part_name, c);
  for (const SourceClip& c : part.source_clips) add_part_clip(c.source, c.clip);
  return out;
}

std::vector<int> iota_map(int n, int offset) {
  std::vector<int> m(n);
  for (int i = 0; i < n; ++i) m[i] = offset + i;
  return m;
}

}  // namespace

Part renumber_part(const Part& p, const std::vector<int>& vmap, const std::vector<int>& fmap, const std::vector<int>& jmap) {
  Part q;
  q.label = p.label;
  for (int j : p.joints)
    if (j >= 0 && j < static_cast<int>(jmap.size()) && jmap[j] >= 0) q.joints.push_back(jmap[j]);
  for (int f : p.faces)
    if (f >= 0 && f < static_cast<int>(fmap.size()) && fmap[f] >= 0) q.faces.push_back(fmap[f]);
  for (const auto& loop : p.boundary_loops) {
    std::vector<int> l;
    bool ok = true;
    for (int v : loop) {
      ok = ok && v >= 0 && v < static_cast<int>(vmap.size()) && vmap[v] >= 0;
      if (ok) l.push_back(vmap[v]);
    }
    if (ok && !l.empty()) q.boundary_loops.push_back(std::move(l));
  }
  return q;
}

Result<MergeResult> merge_models(const RiggedModel& main, const std::vector<int>& main_loop, const RiggedModel& part,
                                 const std::vector<int>& part_loop, const MergeOptions& opts) {
  const auto t_start = Clock::now();
  if (!main.rigged()) return bad_input("", "merge: the main model has no skeleton");
  if (!part.rigged()) return bad_input("", "merge: the part has no skeleton");
  auto check_weights = [](const RiggedModel& m, const char* what) -> std::optional<Error> {
    if (m.weights.rows() != m.mesh.num_vertices() || m.weights.cols() != m.skeleton.size())
      return bad_input("", std::string("merge: the ") + what + " weights are " + std::to_string(m.weights.rows()) +
                               " by " + std::to_string(m.weights.cols()) + ", not #V by #J");
    return std::nullopt;
  };
  if (auto e = check_weights(main, "main model's")) return *e;
  if (auto e = check_weights(part, "part's")) return *e;

  MergeResult out;
  MergeReport& rep = out.report;

  // 4.1. The part's material indices move past main's, so that seam faces copy the right ones.
  auto t0 = Clock::now();
  const Mesh* part_mesh = &part.mesh;
  Mesh shifted_materials;
  if (!main.materials.empty() && !part.materials.empty()) {
    shifted_materials = part.mesh;
    if (shifted_materials.FM.size() == 0) shifted_materials.FM = Eigen::VectorXi::Zero(part.mesh.num_faces());
    shifted_materials.FM.array() += static_cast<int>(main.materials.size());
    part_mesh = &shifted_materials;
  }
  auto surface = surface_merge(main.mesh, main_loop, *part_mesh, part_loop, opts.surface);
  if (!surface) return surface.error();
  out.surface = std::move(surface.value());
  rep.surface_ms = ms_since(t0);

  // 4.2, with the part's skeleton moved as surface_merge moved its mesh.
  t0 = Clock::now();
  Skeleton part_skeleton = part.skeleton;
  translate_skeleton(part_skeleton, out.surface.part_shift);
  auto skel = skeleton_merge(main.skeleton, main.clips, part_skeleton, opts.skeleton);
  if (!skel) return skel.error();
  out.skeleton = std::move(skel.value());
  rep.skeleton_ms = ms_since(t0);

  RiggedModel& M = out.model;
  M.mesh = std::move(out.surface.mesh);
  out.surface.mesh = Mesh{};
  M.skeleton = out.skeleton.skeleton;
  M.clips = std::move(out.skeleton.clips);
  out.skeleton.clips.clear();
  fill_provenance(M.skeleton, main.skeleton, out.skeleton.main_to_merged, source_name(main, "main"));
  fill_provenance(M.skeleton, part.skeleton, out.skeleton.part_to_merged, source_name(part, "part"));
  M.source_clips = carry_source_clips(main, part, source_name(part, "part"), out.skeleton);
  merge_materials(main, part, M);
  M.meta = main.meta;
  M.meta.entry.reset();  // a merged creature is no repository entry
  {
    const int nfm = main.mesh.num_faces();
    M.meta.parts.clear();
    const std::vector<int> main_faces = iota_map(nfm, 0), part_faces = iota_map(part.mesh.num_faces(), nfm);
    for (const Part& p : main.meta.parts)
      M.meta.parts.push_back(renumber_part(p, out.surface.main_to_merged, main_faces, out.skeleton.main_to_merged));
    for (const Part& p : part.meta.parts)
      M.meta.parts.push_back(renumber_part(p, out.surface.part_to_merged, part_faces, out.skeleton.part_to_merged));
  }

  // 4.3. Carry the weights over, then recompute them where the merge made them wrong.
  const int nv = M.mesh.num_vertices(), nj = M.skeleton.size();
  t0 = Clock::now();
  SkinWeights W = carry_weights(main_weights_to_merged(main.skeleton, main.mesh.V, main.weights, out.skeleton),
                                part_weights_to_merged(part.weights, out.skeleton), out.surface, nv, nj);
  normalize_weights(W);
  rep.carry_ms = ms_since(t0);

  auto guarded = guard("", [&]() -> Status {
    auto t1 = Clock::now();
    auto occ = RayOccluder::build(M.mesh.V, M.mesh.F);
    if (!occ) return occ.error();
    rep.occluder_ms = ms_since(t1);

    auto full_solve = [&](BoneHeatStats* st) -> Result<SkinWeights> {
      return bone_heat(M.mesh.V, M.mesh.F, M.skeleton, opts.heat, st, &*occ);
    };
    if (!opts.local_update) {
      t1 = Clock::now();
      auto full = full_solve(&rep.heat);
      if (!full) return full.error();
      M.weights = std::move(full.value());
      rep.heat_ms = ms_since(t1);
      rep.region_vertices = nv;
      for (int j = 0; j < nj; ++j) rep.dirty_joints.push_back(j);
      return Status();
    }

    std::vector<char> is_seed(nv, 0);
    for (int f : out.surface.seam_faces)
      for (int k = 0; k < 3; ++k) is_seed[M.mesh.F(f, k)] = 1;
    for (int v : out.surface.moved_vertices) is_seed[v] = 1;
    std::vector<int> seeds;
    for (int v = 0; v < nv; ++v)
      if (is_seed[v]) seeds.push_back(v);
    rep.seed_vertices = static_cast<int>(seeds.size());

    t1 = Clock::now();
    auto region = dirty_region(M.mesh.V, M.mesh.F, M.skeleton, W, seeds, opts.heat, opts.dirty, &*occ);
    if (!region) return region.error();
    rep.dirty_vertices = static_cast<int>(region->dirty.size());
    if (opts.recompute_seam) widen_to_seam(*region, M.mesh.F, W, seeds, out.skeleton, opts.dirty);
    rep.dirty_ms = ms_since(t1);
    rep.region_vertices = static_cast<int>(region->region.size());
    rep.dirty_joints = region->joints;

    t1 = Clock::now();
    auto local = bone_heat_local(M.mesh.V, M.mesh.F, M.skeleton, W, region->region, region->joints, opts.heat,
                                 &rep.heat, &*occ);
    if (!local) return local.error();
    rep.heat_ms = ms_since(t1);
    if (!validate_weights(*local).empty()) {
      // Only a carried row left empty outside the region gets here; the full solve has none.
      auto full = full_solve(&rep.heat);
      if (!full) return full.error();
      local = std::move(full);
      rep.fell_back_to_full = true;
    }
    M.weights = std::move(local.value());

    if (opts.compare_full) {
      t1 = Clock::now();
      auto full = full_solve(nullptr);
      if (!full) return full.error();
      rep.full_ms = ms_since(t1);
      std::tie(rep.max_difference, rep.mean_difference) = region_difference(M.weights, *full, region->region);
      std::tie(rep.carried_max_difference, rep.carried_mean_difference) = region_difference(W, *full, region->region);
      std::vector<char> in(nv, 0);
      for (int v : region->region) in[v] = 1;
      std::vector<int> outside;
      for (int v = 0; v < nv; ++v)
        if (!in[v]) outside.push_back(v);
      std::tie(rep.outside_max_difference, rep.outside_mean_difference) = region_difference(M.weights, *full, outside);
      const double local_ms = rep.dirty_ms + rep.heat_ms;
      rep.speedup = local_ms > 0 ? rep.full_ms / local_ms : 0.0;
      rep.compared = true;
    }
    return Status();
  });
  if (!guarded.ok()) return guarded.error();
  rep.total_ms = ms_since(t_start) - rep.full_ms;
  return out;
}

namespace {

// The faces listed, as a mesh of their own with vertices renumbered; new_to_old gets the vertex map.
// UV and normal tables are kept whole (corners still index them); colours follow the vertices.
Mesh sub_mesh(const Mesh& m, const std::vector<int>& faces, std::vector<int>& old_to_new, std::vector<int>& new_to_old) {
  old_to_new.assign(m.num_vertices(), -1);
  new_to_old.clear();
  for (int f : faces)
    for (int k = 0; k < 3; ++k)
      if (int& v = old_to_new[m.F(f, k)]; v < 0) {
        v = static_cast<int>(new_to_old.size());
        new_to_old.push_back(m.F(f, k));
      }
  Mesh s;
  const int n = static_cast<int>(new_to_old.size()), nf = static_cast<int>(faces.size());
  s.V.resize(n, 3);
  for (int i = 0; i < n; ++i) s.V.row(i) = m.V.row(new_to_old[i]);
  if (m.C.rows()) {
    s.C.resize(n, 4);
    for (int i = 0; i < n; ++i) s.C.row(i) = m.C.row(new_to_old[i]);
  }
  s.F.resize(nf, 3);
  for (int i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k) s.F(i, k) = old_to_new[m.F(faces[i], k)];
  if (m.has_uv()) {
    s.TC = m.TC;
    s.FTC.resize(nf, 3);
    for (int i = 0; i < nf; ++i) s.FTC.row(i) = m.FTC.row(faces[i]);
  }
  if (m.has_normals()) {
    s.N = m.N;
    s.FN.resize(nf, 3);
    for (int i = 0; i < nf; ++i) s.FN.row(i) = m.FN.row(faces[i]);
  }
  if (m.FM.size()) {
    s.FM.resize(nf);
    for (int i = 0; i < nf; ++i) s.FM[i] = m.FM[faces[i]];
  }
  return s;
}

// Rows of W for the listed vertices, each joint sent through jmap (joint -> joint of the side, never
// -1), duplicates summed and rows renormalized.
SkinWeights sub_weights(const SkinWeights& W, const std::vector<int>& vertices, const std::vector<int>& jmap, int nj) {
  std::vector<Eigen::Triplet<double>> trip;
  for (int i = 0; i < static_cast<int>(vertices.size()); ++i)
    for (SkinWeights::InnerIterator it(W, vertices[i]); it; ++it) trip.emplace_back(i, jmap[it.col()], it.value());
  SkinWeights out(static_cast<int>(vertices.size()), nj);
  out.setFromTriplets(trip.begin(), trip.end());
  normalize_weights(out);
  out.makeCompressed();
  return out;
}

}  // namespace

namespace {

// Which joints a cut removed (the part's subtree) and where each lands on its side.
struct JointSplit {
  const std::vector<char>& removed;   // #J: in the part
  const std::vector<char>& new_root;  // #J: a part joint whose parent stayed with the rest
  const std::vector<int>& rest_j;     // #J: index in the rest's skeleton, -1 in the part
  const std::vector<int>& part_j;     // #J: index in the part's skeleton, -1 in the rest
  const std::vector<Eigen::Matrix4d>& rest_global;  // #J rest global transforms of s
};

// A clip of skeleton s split into the rest's channels (rc) and the part's (pc); a new root's keys,
// relative to the parent it lost, are composed with that parent's rest global transform.
void split_clip_channels(const Skeleton& s, const JointSplit& js, const Clip& c, Clip& rc, Clip& pc) {
  rc = Clip{c.name, {}};
  pc = Clip{c.name, {}};
  for (const JointAnimation& ch : c.channels) {
    if (ch.joint < 0 || ch.joint >= s.size()) continue;
    JointAnimation a = ch;
    if (!js.removed[ch.joint]) {
      a.joint = js.rest_j[ch.joint];
      rc.channels.push_back(std::move(a));
      continue;
    }
    a.joint = js.part_j[ch.joint];
    if (js.new_root[ch.joint]) {
      // Keys were relative to the lost parent: compose with its rest global transform.
      const Eigen::Matrix4d G = js.rest_global[s.joints[ch.joint].parent];
      const Trs g = Trs::from_matrix(G);
      for (auto& v : a.translation.values) v = (G * v.homogeneous()).head<3>();
      if (a.translation.interpolation == Interpolation::CubicSpline)
        for (size_t i = 0; i < a.translation.values.size(); ++i)
          if (i % 3 != 1) a.translation.values[i] = G.block<3, 3>(0, 0) * ch.translation.values[i];
      for (auto& q : a.rotation.values) q = g.r * q;
      for (auto& s : a.scale.values) s = s.cwiseProduct(g.s);
    }
    pc.channels.push_back(std::move(a));
  }
}

}  // namespace

Result<RemovedPart> remove_part(const RiggedModel& m, const Part& p) {
  const int nf = m.mesh.num_faces(), nv = m.mesh.num_vertices(), nj = m.skeleton.size();
  if (p.faces.empty()) return bad_input("", "remove part '" + p.label + "': the part has no faces");
  std::vector<char> in_part(nf, 0);
  for (int f : p.faces) {
    if (f < 0 || f >= nf) return bad_input("", "remove part '" + p.label + "': face " + std::to_string(f) + " is out of range");
    in_part[f] = 1;
  }
  std::vector<int> part_faces, rest_faces;
  for (int f = 0; f < nf; ++f) (in_part[f] ? part_faces : rest_faces).push_back(f);
  if (rest_faces.empty()) return bad_input("", "remove part '" + p.label + "': the part is the whole model");
  for (int j : p.joints)
    if (j < 0 || j >= nj) return bad_input("", "remove part '" + p.label + "': joint " + std::to_string(j) + " is out of range");

  RemovedPart out;
  std::vector<int> rest_v, part_v;  // model vertex -> side vertex
  out.rest.mesh = sub_mesh(m.mesh, rest_faces, rest_v, out.rest_to_model);
  out.part.mesh = sub_mesh(m.mesh, part_faces, part_v, out.part_to_model);

  // The cut loops, in model indices: given, or the part's boundary loops that the rest shares.
  std::vector<std::vector<int>> loops = p.boundary_loops;
  if (loops.empty()) {
    for (const auto& l : boundary_loops(out.part.mesh.F, out.part.mesh.num_vertices())) {
      std::vector<int> model_loop;
      bool shared = true;
      for (int v : l) {
        model_loop.push_back(out.part_to_model[v]);
        shared = shared && rest_v[model_loop.back()] >= 0;
      }
      if (shared) loops.push_back(std::move(model_loop));
    }
    if (loops.empty()) return bad_input("", "remove part '" + p.label + "': the part has no boundary with the rest of the model");
  }
  for (const auto& l : loops) {
    if (l.size() < 3) return bad_input("", "remove part '" + p.label + "': a boundary loop has fewer than 3 vertices");
    std::vector<int> rl, pl;
    for (int v : l) {
      if (v < 0 || v >= nv || rest_v[v] < 0 || part_v[v] < 0)
        return bad_input("", "remove part '" + p.label + "': boundary loop vertex " + std::to_string(v) + " is not on the cut");
      rl.push_back(rest_v[v]);
      pl.push_back(part_v[v]);
    }
    out.rest_loops.push_back(std::move(rl));
    out.part_loops.push_back(std::move(pl));
  }

  out.rest.materials = out.part.materials = m.materials;
  out.rest.images = out.part.images = m.images;
  out.rest.meta = out.part.meta = m.meta;
  out.rest.meta.entry.reset();
  out.part.meta.entry.reset();
  out.rest.meta.parts.clear();
  out.part.meta.parts.clear();

  // Joints: the part's and all their descendants go; parents precede children, so one pass.
  std::vector<char> removed(nj, 0);
  for (int j : p.joints) removed[j] = 1;
  for (int j = 0; j < nj; ++j)
    if (m.skeleton.joints[j].parent >= 0 && removed[m.skeleton.joints[j].parent]) removed[j] = 1;
  std::vector<int> rest_j(nj, -1), part_j(nj, -1);
  for (int j = 0; j < nj; ++j) {
    std::vector<int>& side = removed[j] ? out.part_joints : out.rest_joints;
    (removed[j] ? part_j : rest_j)[j] = static_cast<int>(side.size());
    side.push_back(j);
  }
  if (nj > 0 && out.rest_joints.empty())
    return bad_input("", "remove part '" + p.label + "': the part takes every joint of the model");

  std::vector<int> rest_fmap(nf, -1), part_fmap(nf, -1);
  for (int i = 0; i < static_cast<int>(rest_faces.size()); ++i) rest_fmap[rest_faces[i]] = i;
  for (int i = 0; i < static_cast<int>(part_faces.size()); ++i) part_fmap[part_faces[i]] = i;
  for (const Part& q : m.meta.parts)
    if (q.label != p.label) out.rest.meta.parts.push_back(renumber_part(q, rest_v, rest_fmap, rest_j));
  {
    Part q = renumber_part(p, part_v, part_fmap, part_j);
    q.joints.clear();
    for (int k = 0; k < static_cast<int>(out.part_joints.size()); ++k) q.joints.push_back(k);
    q.boundary_loops = out.part_loops;
    out.part.meta.parts.push_back(std::move(q));
  }
  if (nj == 0) return out;

  const std::vector<Eigen::Matrix4d> rest_global = rest_global_transforms(m.skeleton);
  for (int j : out.rest_joints) {
    Joint jt = m.skeleton.joints[j];
    if (jt.parent >= 0) jt.parent = rest_j[jt.parent];
    out.rest.skeleton.joints.push_back(std::move(jt));
  }
  std::vector<char> new_root(nj, 0);
  for (int j : out.part_joints) {
    Joint jt = m.skeleton.joints[j];
    if (jt.parent >= 0 && removed[jt.parent]) {
      jt.parent = part_j[jt.parent];
    } else {
      if (jt.parent >= 0) new_root[j] = 1;
      jt.parent = -1;
      jt.rest = Trs::from_matrix(rest_global[j]);
    }
    out.part.skeleton.joints.push_back(std::move(jt));
  }

  // Weight on a joint a side lost goes to the nearest joint it kept.
  std::vector<int> rest_jmap(nj), part_jmap(nj);
  for (int j = 0; j < nj; ++j) {
    int a = j;
    while (a >= 0 && removed[a]) a = m.skeleton.joints[a].parent;
    rest_jmap[j] = a >= 0 ? rest_j[a] : 0;
    part_jmap[j] = removed[j] ? part_j[j] : 0;
  }
  if (m.weights.rows() == nv && m.weights.cols() == nj) {
    out.rest.weights = sub_weights(m.weights, out.rest_to_model, rest_jmap, static_cast<int>(out.rest_joints.size()));
    if (!out.part_joints.empty())
      out.part.weights = sub_weights(m.weights, out.part_to_model, part_jmap, static_cast<int>(out.part_joints.size()));
  }

  // Each clip splits into the rest's channels and the part's.
  const JointSplit js{removed, new_root, rest_j, part_j, rest_global};
  auto split_clip = [&](const Clip& c, Clip& rc, Clip& pc) { split_clip_channels(m.skeleton, js, c, rc, pc); };
  for (const Clip& c : m.clips) {
    Clip rc, pc;
    split_clip(c, rc, pc);
    out.rest.clips.push_back(std::move(rc));
    out.part.clips.push_back(std::move(pc));
  }
  // Source motion follows its joints; a side keeps only the clips with a channel left.
  for (const SourceClip& sc : m.source_clips) {
    SourceClip r{sc.source, {}}, q{sc.source, {}};
    split_clip(sc.clip, r.clip, q.clip);
    if (!r.clip.channels.empty()) out.rest.source_clips.push_back(std::move(r));
    if (!q.clip.channels.empty()) out.part.source_clips.push_back(std::move(q));
  }
  return out;
}

}  // namespace chimera
