// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/ingest_character.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <tuple>

#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/winding_number.hpp"
#include "chimera/ingest/geometry_frame.hpp"
#include "chimera/ingest/label_hips.hpp"
#include "chimera/rig/skeleton_templates.hpp"

namespace chimera {

namespace {

using Clock = std::chrono::steady_clock;

class StepTimer {
 public:
  StepTimer(IngestReport& r, const IngestOptions& o) : report_(r), opts_(o) {}
  void start(const std::string& step) {
    stop();
    step_ = step;
    t0_ = Clock::now();
    if (opts_.progress) opts_.progress(step);
  }
  void stop() {
    if (step_.empty()) return;
    report_.seconds.emplace_back(step_, std::chrono::duration<double>(Clock::now() - t0_).count());
    step_.clear();
  }

 private:
  IngestReport& report_;
  const IngestOptions& opts_;
  std::string step_;
  Clock::time_point t0_;
};

int count_joints_inside(const RiggedModel& m, std::vector<std::string>* outside) {
  const auto G = rest_global_transforms(m.skeleton);
  int inside = 0;
  for (int j = 0; j < m.skeleton.size(); ++j) {
    const Eigen::Vector3d p = G[j].block<3, 1>(0, 3);
    if (winding_number(m.mesh.V, m.mesh.F, p) > 0.5) ++inside;
    else if (outside) outside->push_back(m.skeleton.joints[j].name);
  }
  return inside;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json segment_report_json(const SegmentReport& r) {
  nlohmann::json parts = nlohmann::json::array();
  for (const SegmentPartReport& p : r.parts)
    parts.push_back({{"label", p.label},
                     {"faces", p.faces},
                     {"loop_sizes", p.loop_sizes},
                     {"area", p.area},
                     {"volume", p.volume},
                     {"cut", p.cut}});
  return {{"parts", parts},
          {"cut_vertices_added", r.cut_vertices_added},
          {"faces_added", r.faces_added},
          {"absorbed", r.absorbed}};
}

nlohmann::json frame_report_json(const FrameReport& f) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) R.push_back({f.rotation(r, 0), f.rotation(r, 1), f.rotation(r, 2)});
  return {{"method", f.method},
          {"rotation", R},
          {"translation", vec(f.translation)},
          {"scale", f.scale},
          {"source_height", f.source_height},
          {"up_confidence", f.up_confidence},
          {"left_confidence", f.left_confidence},
          {"sole_plane", f.sole_plane},
          {"snapped", f.snapped}};
}

// Faces of (V, F) that are not faces of (V0, F0) with the same vertex indices and positions.
std::vector<int> edited_faces(const MatrixX3d& V, const MatrixX3i& F, const MatrixX3d& V0, const MatrixX3i& F0) {
  auto key = [](int a, int b, int c) {  // rotation-invariant: the smallest index first
    if (b < a && b < c) std::tie(a, b, c) = std::make_tuple(b, c, a);
    else if (c < a && c < b) std::tie(a, b, c) = std::make_tuple(c, a, b);
    return std::array<int, 3>{a, b, c};
  };
  std::set<std::array<int, 3>> old_faces;
  for (int f = 0; f < F0.rows(); ++f) old_faces.insert(key(F0(f, 0), F0(f, 1), F0(f, 2)));
  std::vector<char> moved(V.rows(), 1);
  for (int v = 0; v < std::min<Eigen::Index>(V.rows(), V0.rows()); ++v) moved[v] = V.row(v) != V0.row(v);
  std::vector<int> out;
  for (int f = 0; f < F.rows(); ++f)
    if (moved[F(f, 0)] || moved[F(f, 1)] || moved[F(f, 2)] || !old_faces.count(key(F(f, 0), F(f, 1), F(f, 2))))
      out.push_back(f);
  return out;
}

// is_watertight_solid, with the self-intersection test limited to the faces that differ from
// (V0, F0) when those are given (a mesh known not to intersect itself before the edit).
bool is_solid_after_edit(const MatrixX3d& V, const MatrixX3i& F, const MatrixX3d* V0, const MatrixX3i* F0,
                         std::string* why) {
  if (!V0 || !F0) return is_watertight_solid(V, F, why);
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (F.rows() == 0) return fail("no faces");
  const TopologyReport t = analyze_topology(F, static_cast<int>(V.rows()));
  if (!t.closed() || !t.manifold() || !t.oriented() || t.components != 1 || !(signed_volume(V, F) > 0))
    return is_watertight_solid(V, F, why);  // for its message
  if (!self_intersecting_faces(V, F, edited_faces(V, F, *V0, *F0), 1).empty())
    return fail("self-intersecting faces");
  return true;
}

// embed_skeleton on a skeleton already at hand (the frame's), falling back to its retries on
// freshly contracted skeletons only when the fit is poor; the better embedding is kept.
Result<EmbedResult> embed_skeleton_reusing(const MatrixX3d& V, const MatrixX3i& F, const CurveSkeleton& cs,
                                           const SkeletonTemplate& t, const EmbedOptions& opts) {
  Result<EmbedResult> first = cs.num_nodes() >= 2 ? embed_skeleton(V, F, cs, t, opts)
                                                  : Result<EmbedResult>(bad_input("", "no curve skeleton"));
  if (first && first->cost_per_bone <= opts.retry_cost_per_bone) return first;
  Result<EmbedResult> retry = embed_skeleton(V, F, t, opts);
  if (!retry || (first && first->cost <= retry->cost)) return first ? std::move(first) : std::move(retry);
  return retry;
}

// The placement half of the canonical frame for a known rotation: bounding-box centre at
// x = z = 0, lowest point at y = 0, height opts.target_height.
FrameReport frame_from_rotation(const RiggedModel& m, const Eigen::Matrix3d& R, const std::string& method,
                                const FrameOptions& opts) {
  const MatrixX3d V = m.mesh.V * R.transpose();
  const Eigen::Vector3d lo = V.colwise().minCoeff().transpose(), hi = V.colwise().maxCoeff().transpose();
  FrameReport f;
  f.rotation = R;
  f.method = method;
  f.source_height = hi.y() - lo.y();
  f.scale = opts.target_height > 0 && f.source_height > 0 ? opts.target_height / f.source_height : 1.0;
  f.translation = -f.scale * Eigen::Vector3d(0.5 * (lo.x() + hi.x()), lo.y(), 0.5 * (lo.z() + hi.z()));
  return f;
}

}  // namespace

nlohmann::json IngestReport::timings_json() const {
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [step, s] : seconds) t[step] = s;
  t["total"] = total_seconds;
  return t;
}

nlohmann::json IngestReport::to_json() const {
  nlohmann::json j;
  const WatertightReport& w = watertight;
  j["watertight"] = {{"summary", w.summary()},
                     {"already_watertight", w.already_watertight},
                     {"steps", w.steps},
                     {"components_before", w.components_before},
                     {"boundary_edges_before", w.boundary_edges_before},
                     {"components_removed", w.components_removed},
                     {"holes_filled", w.holes_filled},
                     {"union_used", w.union_used},
                     {"bridges", w.bridges},
                     {"wrap_used", w.wrap_used},
                     {"self_intersections_before", w.self_intersections_before},
                     {"self_intersections_removed", w.self_intersections_removed},
                     {"self_intersections_after", w.self_intersections_after},
                     {"faces_before", w.faces_before},
                     {"faces_after", w.faces_after},
                     {"genus_after", w.genus_after},
                     {"max_weight_transfer_distance", w.max_weight_transfer_distance},
                     {"weight_junction_edges", w.weight_junction_edges},
                     {"weight_blended_vertices", w.weight_blended_vertices}};
  j["frame"] = frame_report_json(frame);
  j["autorigged"] = autorigged;
  j["reskinned"] = reskinned;
  j["class_source"] = class_source;
  if (!class_reason.empty()) j["class_reason"] = class_reason;
  if (guess) {
    j["class_guess"] = {{"class", to_string(guess->character_class)},
                        {"confidence", guess->confidence},
                        {"feet", guess->feet},
                        {"lean_deg", guess->lean_deg},
                        {"score", {guess->score[0], guess->score[1], guess->score[2]}},
                        {"reason", guess->reason}};
  }
  if (autorigged) {
    nlohmann::json ej = nlohmann::json::array();
    for (const JointReport& r : embedded_joints)
      ej.push_back({{"name", r.name},
                    {"label", r.label},
                    {"position", vec(r.position)},
                    {"inside", r.inside},
                    {"winding_number", r.winding_number},
                    {"distance_to_medial", r.distance_to_medial},
                    {"distance_to_surface", r.distance_to_surface},
                    {"moved_inside", r.moved_inside}});
    j["embedded_joints"] = ej;
    j["dropped_joints"] = dropped_joints;
  }
  j["joints_inside"] = joints_inside;
  j["labels"] = {{"method", labels.method}, {"labelled", labels.labelled}, {"unlabelled", labels.unlabelled}};
  j["segments"] = segment_report_json(segments);
  j["symmetry"] = {{"normal", vec(symmetry.plane.normal)},
                   {"offset", symmetry.plane.offset},
                   {"error", symmetry.plane.error},
                   {"relative_error", symmetry.relative_error},
                   {"joint_pairs", symmetry.joint_pairs.size()}};
  j["seconds"] = timings_json();
  return j;
}

IngestOptions::IngestOptions() {
  // A repository entry must not intersect itself (segmentation, merging and printing assume a
  // solid), so a closed self-intersecting input is repaired rather than kept as modelled.
  watertight.keep_closed_self_intersecting = false;
  watertight.max_local_repair_pairs = 2000;
}

Result<IngestResult> ingest_character(const RiggedModel& input, const IngestOptions& opts) {
  const std::string file = input.meta.source_file;
  const auto t_start = Clock::now();
  IngestResult out;
  out.model = input;
  RiggedModel& m = out.model;
  IngestReport& rep = out.report;
  StepTimer timer(rep, opts);

  if (m.mesh.num_faces() == 0) return bad_input(file, "has no surface to ingest (a motion or skeleton only)");

  timer.start("watertight");
  {
    auto w = make_watertight(m, opts.watertight);
    if (!w) return bad_input(file, w.error().message);
    rep.watertight = *w;
  }

  const bool rigged = input.rigged();
  if (rigged) {
    timer.start("label");
    auto l = label_joints(m.skeleton, opts.character_class.value_or(CharacterClass::Unknown), m.mesh.V, m.weights);
    if (!l) return bad_input(file, l.error().message);
    rep.labels = *l;
    label_hips(m.skeleton);

    std::vector<std::string> outside;
    const int inside = count_joints_inside(m, &outside);
    if (inside < opts.min_joints_inside * m.skeleton.size())
      return bad_input(file, "skeleton lies outside the mesh (" + std::to_string(inside) + " of " +
                                 std::to_string(m.skeleton.size()) + " joints inside, e.g. '" +
                                 (outside.empty() ? std::string() : outside.front()) + "' is outside)");
    rep.joints_inside = inside;  // the frame is a similarity: insideness does not change

    timer.start("frame");
    auto f = skeleton_frame(m, opts.frame);
    if (!f) return bad_input(file, f.error().message);
    rep.frame = *f;
    if (Status s = apply_frame(m, rep.frame); !s) return bad_input(file, s.error().message);

    if (opts.character_class) {
      m.meta.character_class = *opts.character_class;
      rep.class_source = "given";
    } else {
      m.meta.character_class = class_from_labels(m.skeleton);
      rep.class_source = "labels";
    }
    if (opts.reskin) {
      timer.start("weights");
      auto w = bone_heat(m.mesh.V, m.mesh.F, m.skeleton, opts.heat);
      if (!w) return bad_input(file, w.error().message);
      m.weights = std::move(*w);
      rep.reskinned = true;
    }
  } else {
    timer.start("frame");
    auto g = geometry_frame(m.mesh.V, m.mesh.F, opts.geometry_frame);
    if (!g) return bad_input(file, g.error().message);
    rep.frame = frame_from_rotation(m, g->rotation, "geometry", opts.frame);
    rep.frame.up_confidence = g->confidence;
    const CharacterClass frame_guess = g->guessed;
    const std::string frame_reason = g->reason;
    if (Status s = apply_frame(m, rep.frame); !s) return bad_input(file, s.error().message);
    // The frame's curve skeleton, moved with the mesh: place_in_frame is apply_frame's placement
    // before its scale.
    CurveSkeleton cs = std::move(g->skeleton);
    cs.P *= rep.frame.scale;
    cs.surface *= rep.frame.scale;

    timer.start("rig");
    CharacterClass cls = CharacterClass::Unknown;
    if (opts.character_class) {
      cls = *opts.character_class;
      rep.class_source = "given";
    } else if (frame_guess != CharacterClass::Unknown) {
      // geometry_frame embedded every template in both forward signs to orient the mesh; its
      // winner is the class guess, at no further cost.
      cls = frame_guess;
      rep.class_source = "guessed";
      rep.class_reason = frame_reason;
    } else {
      auto guess = guess_class(m.mesh.V, m.mesh.F, opts.guess);
      if (!guess) return bad_input(file, "cannot guess the character class: " + guess.error().message);
      cls = guess->character_class;
      rep.class_source = "guessed";
      rep.class_reason = guess->reason;
      rep.guess = *guess;
    }
    m.meta.character_class = cls;
    auto e = embed_skeleton_reusing(m.mesh.V, m.mesh.F, cs, skeleton_template(cls), opts.embed);
    if (!e) return bad_input(file, "cannot embed the " + std::string(to_string(cls)) + " skeleton: " + e.error().message);
    m.skeleton = e->skeleton;
    label_hips(m.skeleton);
    rep.embedded_joints = e->joints;
    rep.joints_inside = e->num_inside();
    rep.dropped_joints = e->dropped;
    rep.autorigged = true;
    m.clips.clear();

    timer.start("weights");
    auto w = bone_heat(m.mesh.V, m.mesh.F, m.skeleton, opts.heat);
    if (!w) return bad_input(file, w.error().message);
    m.weights = std::move(*w);
    rep.reskinned = true;
    rep.labels.method = "template";
    rep.labels.labelled = m.skeleton.size();
  }

  timer.start("segment");
  const MatrixX3d V_unsegmented = m.mesh.V;
  const MatrixX3i F_unsegmented = m.mesh.F;
  {
    auto s = segment_parts(m, opts.segment);
    if (!s) return bad_input(file, s.error().message);
    rep.segments = *s;
  }

  timer.start("symmetry");
  {
    // The canonical frame put the plane at x = 0 already; refining from there alone skips the
    // other candidates' refinements.
    SymmetryOptions so = opts.symmetry;
    if (!so.start) so.start = SymmetryPlane{Eigen::Vector3d::UnitX(), 0.0, 0.0};
    rep.symmetry = detect_symmetry(m.mesh.V, m.mesh.F, m.skeleton, so);
  }
  m.meta.symmetry = rep.symmetry.plane;

  timer.start("check");
  std::string why;
  // make_watertight's result has no self-intersections (ingest does not keep intersecting inputs)
  // and the frame only moved it rigidly, so only the faces segmentation cut need the expensive
  // test; an input kept as modelled gets the whole one.
  const bool whole = rep.watertight.self_intersections_after > 0 || opts.watertight.keep_closed_self_intersecting;
  if (!is_solid_after_edit(m.mesh.V, m.mesh.F,
                           whole ? nullptr : &V_unsegmented, whole ? nullptr : &F_unsegmented, &why))
    return bad_input(file, "ingested surface is not a solid: " + why);
  if (const std::string e = validate_weights(m.weights); !e.empty())
    return bad_input(file, "ingested weights are invalid: " + e);
  if (const std::string e = validate_model(m); !e.empty()) return bad_input(file, "ingested model is invalid: " + e);
  timer.stop();
  rep.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  return out;
}

}  // namespace chimera
