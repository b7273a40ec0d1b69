// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/fabricate_model.hpp"
#include "chimera/fabricate/joint_from_pins.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <cstdlib>
#include <set>
#include <sstream>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/nearest_rotation.hpp"
#include "chimera/core/point_index.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/fabricate/cross_section.hpp"
#include "chimera/fabricate/cut_pieces.hpp"
#include "chimera/fabricate/settle_pose.hpp"
#include "chimera/fabricate/mesh_distance.hpp"
#include "chimera/fabricate/solid_boolean.hpp"
#include "chimera/fabricate/solid_primitives.hpp"

namespace chimera {

PoseSet clip_poses(const RiggedModel& m, const Clip& c, int count, KeyPoseChoice choice, const Trace& tr) {
  PoseSet ps;
  const double T = c.duration();
  std::vector<double> times;
  if (choice == KeyPoseChoice::Standing) {
    const auto sc = score_key_poses(m, c);
    for (const auto& x : sc) trace(tr, "key t=%.3f margin=%.4f tilt=%.1f rests=%d", x.time, x.margin, x.tilt_deg, int(x.rests));
    times = select_key_poses(sc, T, count);
  }
  // Evenly over the cycle without its last instant, which loops back to the first.
  if (static_cast<int>(times.size()) != count) {
    times.clear();
    for (int k = 0; k < count; ++k) times.push_back(T * k / std::max(1, count));
  }
  for (double t : times) {
    ps.key.push_back(sample_clip(m.skeleton, c, t));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s@%.3fs", c.name.c_str(), t);
    ps.names.push_back(buf);
  }
  for (int k = 0; k < 24; ++k) ps.motion.push_back(sample_clip(m.skeleton, c, T * k / 24));
  return ps;
}

namespace {
using Clock = std::chrono::steady_clock;

std::string fmt(const char* f, double a, double b = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

Eigen::Matrix4d translation(const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() = t;
  return m;
}

Eigen::Matrix3d rotation_part(const Eigen::Matrix4d& m) { return nearest_rotation(m.topLeftCorner<3, 3>()); }

// A pose of the model scaled by s and shifted by t: roots move with the similarity, every local
// translation scales.
Pose scale_pose(const Skeleton& sk, const Pose& p, double s, const Eigen::Vector3d& t) {
  Pose q = p;
  for (int j = 0; j < sk.size() && j < static_cast<int>(q.size()); ++j) {
    q[j].t *= s;
    if (sk.joints[j].parent < 0) q[j].t += t;
  }
  return q;
}

// Which of a joint's side of the skeleton each vertex belongs to: the kept owner with the largest
// summed weight.
std::vector<int> vertex_owner(const SkinWeights& W, const std::vector<int>& joint_piece, int nv) {
  std::vector<int> owner(nv, 0);
  for (int v = 0; v < nv && v < W.outerSize(); ++v) {
    std::map<int, double> acc;
    for (SkinWeights::InnerIterator it(W, v); it; ++it) acc[joint_piece[it.col()]] += it.value();
    double best = -1;
    for (auto& [p, w] : acc)
      if (w > best) {
        best = w;
        owner[v] = p;
      }
  }
  return owner;
}

Eigen::Vector3d mirror_x(const Eigen::Vector3d& p) { return Eigen::Vector3d(-p.x(), p.y(), p.z()); }
}  // namespace

namespace {
// The input errors fabricate reports before any work: no skeleton or weights, no poses, and
// --keep-joint, --joint or --drop-pose naming what is not there.
Status check_fabrication_input(const RiggedModel& input, const PoseSet& input_poses, const FabricateOptions& o) {
  if (!input.rigged() || input.weights.rows() != input.mesh.num_vertices())
    return bad_input("", "the model has no skeleton and skin weights to fabricate joints from");
  if (input_poses.key.empty()) return bad_input("", "no poses: the model has no clip and no --poses file was given");
  const Skeleton& sk = input.skeleton;
  for (const auto& n : o.keep_joints)
    if (sk.find(n) < 0) return bad_input("", "--keep-joint: no joint named '" + n + "'");
  for (const auto& [n, t] : o.joint_types)
    if (sk.find(n) < 0) return bad_input("", "--joint: no joint named '" + n + "'");
  for (int k : o.drop_poses)
    if (k < 0 || k >= static_cast<int>(input_poses.key.size()))
      return bad_input("", "--drop-pose " + std::to_string(k) + ": there are " + std::to_string(input_poses.key.size()) +
                               " poses (0-based)");
  return {};
}

// Each joint's mirror partner across x = 0: the joint on the other side nearest to its mirror
// image, within tol; only mutual pairs count, and joints within tol / 3 of the plane have none.
// -1 where there is no partner.
std::vector<int> mutual_mirrors(const std::vector<Eigen::Vector3d>& origin, double tol) {
  const int J = static_cast<int>(origin.size());
  std::vector<int> mirror(J, -1);
  for (int j = 0; j < J; ++j) {
    if (std::abs(origin[j].x()) < tol / 3) continue;
    int best = -1;
    double bd = tol;
    for (int k = 0; k < J; ++k) {
      if (k == j || (origin[k].x() > 0) == (origin[j].x() > 0)) continue;
      const double d = (mirror_x(origin[j]) - origin[k]).norm();
      if (d < bd) {
        bd = d;
        best = k;
      }
    }
    mirror[j] = best;
  }
  std::vector<int> out(J, -1);
  for (int j = 0; j < J; ++j)
    if (mirror[j] >= 0 && mirror[mirror[j]] == j) out[j] = mirror[j];
  return out;
}

// What fabricate knows of each joint of the print-scaled skeleton (origin: its rest positions,
// V the scaled mesh): its motion extent rho over the motion poses (paper section 5.1, Eq. 4),
// the weighted sphere fit, whether the user kept it, whether it starts a labelled part
// (critical) and its mirror partner.
std::vector<JointFacts> joint_facts(const RiggedModel& input, const Skeleton& skel, const MatrixX3d& V,
                                    const std::vector<Eigen::Vector3d>& origin, const std::vector<Pose>& motion,
                                    const FabricateOptions& o) {
  const int J = skel.size();
  std::vector<JointFacts> facts(J);
  const auto rho = motion_extent(skel, motion);
  for (int j = 0; j < J; ++j) {
    facts[j].rho = rho[j];
    facts[j].poses = static_cast<int>(motion.size());
    facts[j].sphere = fit_joint_sphere(V, input.weights, j, origin[j]);
    facts[j].user = std::find(o.keep_joints.begin(), o.keep_joints.end(), skel.joints[j].name) != o.keep_joints.end();
    const int p = skel.joints[j].parent;
    const std::string& lab = skel.joints[j].label;
    if (p >= 0 && !lab.empty() && lab != "torso" && lab != skel.joints[p].label) {
      facts[j].critical = true;
      facts[j].part = lab;
    }
  }
  for (const auto& part : input.meta.parts)
    if (!part.joints.empty() && part.label != "torso" && part.joints.front() >= 0 && part.joints.front() < J &&
        skel.joints[part.joints.front()].parent >= 0) {
      facts[part.joints.front()].critical = true;
      facts[part.joints.front()].part = part.label;
    }
  const std::vector<int> mirror = mutual_mirrors(origin, 0.03 * o.height_mm);
  for (int j = 0; j < J; ++j) facts[j].mirror = mirror[j];
  return facts;
}

Result<FabricationResult> fabricate_impl(const RiggedModel& input, const PoseSet& input_poses, const FabricateOptions& o) {
  {
    if (Status st = check_fabrication_input(input, input_poses, o); !st) return st.error();
    const Skeleton& sk = input.skeleton;
    FabricationResult res;
    auto t0 = Clock::now();
    auto lap = [&](const std::string& step) {
      const auto t1 = Clock::now();
      res.timings.emplace_back(step, std::chrono::duration<double>(t1 - t0).count());
      t0 = t1;
    };
    // Fractions from the step shares of a 20k-triangle creature (docs/BENCHMARKS.md).
    auto step_starts = [&](double fraction, const char* step) {
      if (o.progress) o.progress(fraction, step);
    };
    step_starts(0.0, "analysis");
    // Print scale: height_mm tall, resting on y = 0.
    const Box box0 = bounding_box(input.mesh.V);
    const double height = box0.size().y();
    if (!(height > 0)) return bad_input("", "the model has no height");
    const double s = o.height_mm / height;
    res.scale = s;
    const Eigen::Vector3d shift(0, -box0.min.y() * s, 0);
    MatrixX3d V = (input.mesh.V * s).rowwise() + shift.transpose();
    const MatrixX3i& F = input.mesh.F;
    Skeleton skel = sk;
    for (auto& j : skel.joints) {
      j.rest.t *= s;
      if (j.parent < 0) j.rest.t += shift;
    }
    const auto rest_G = rest_global_transforms(skel);
    std::vector<Pose> key, motion;
    for (size_t k = 0; k < input_poses.key.size(); ++k)
      if (std::find(o.drop_poses.begin(), o.drop_poses.end(), static_cast<int>(k)) == o.drop_poses.end()) {
        key.push_back(scale_pose(sk, input_poses.key[k], s, shift));
        res.pose_ids.push_back(static_cast<int>(k));
        res.pose_names.push_back(k < input_poses.names.size() ? input_poses.names[k] : "pose " + std::to_string(k));
      }
    if (key.empty()) return bad_input("", "every pose was dropped");
    for (const auto& p : input_poses.motion.empty() ? input_poses.key : input_poses.motion)
      motion.push_back(scale_pose(sk, p, s, shift));
    // Symmetric partners, critical joints.
    const int J = skel.size();
    std::vector<Eigen::Vector3d> origin(J);
    for (int j = 0; j < J; ++j) origin[j] = rest_G[j].topRightCorner<3, 1>();
    auto children = [&](int j) { return skel.children(j); };
    std::vector<JointFacts> facts = joint_facts(input, skel, V, origin, motion, o);
    // Bone directions and cross-sections.
    std::vector<Eigen::Vector3d> dir(J, Eigen::Vector3d::UnitY());
    for (int j = 0; j < J; ++j) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      const auto ch = children(j);
      for (int c : ch) d += origin[c] - origin[j];
      if (ch.empty() || d.norm() < 1e-9) d = skel.joints[j].parent >= 0 ? Eigen::Vector3d(origin[j] - origin[skel.joints[j].parent]) : Eigen::Vector3d::UnitY();
      if (d.norm() < 1e-9) d = Eigen::Vector3d::UnitY();
      dir[j] = d.normalized();
      facts[j].section_area = cross_section(V, F, origin[j], dir[j]).area;
    }
    lap("analysis");
    step_starts(0.1, "skeleton+cut");
    auto decisions = prune_joints(skel, facts, o.prune);
    const double d = o.joint.clearance;
    // Mechanism sites: along the outgoing bone, the first section whose loop lies on the limb's
    // own surface (a hip joint's plane cuts through the pelvis; a little down the thigh it does
    // not), then the largest ball whose socket keeps min_wall, measured against the surface.
    std::vector<int> dom(V.rows(), 0);
    for (int v = 0; v < V.rows() && v < input.weights.outerSize(); ++v) {
      double best = -1;
      for (SkinWeights::InnerIterator it(input.weights, v); it; ++it)
        if (it.value() > best) {
          best = it.value();
          dom[v] = static_cast<int>(it.col());
        }
    }
    auto descends = [&](int a, int root) {
      while (a >= 0 && a != root) a = skel.joints[a].parent;
      return a == root;
    };
    const PointIndex vindex(V);
    const ClosestPointIndex surface_index(V, F);
    std::vector<JointSite> sites(J);
    std::vector<double> walls(J, 0.0), r_secs(J, 0.0);
    auto forced = [&](int j) { return facts[j].critical || facts[j].user; };
    for (int j = 0; j < J; ++j) {
      if (!decisions[j].keep || skel.joints[j].parent < 0) continue;
      const auto ch = children(j);
      double len = 0;
      for (int c : ch) len = std::max(len, (origin[c] - origin[j]).norm());
      if (len <= 0) len = 2 * std::max(facts[j].sphere.radius, 1.0);
      // Candidates down the bone, then (joint origins of some rigs sit outside the surface) the
      // fitted sphere's centre. Of the loops on the limb's own surface (>= 90% of the loop, else
      // the most owned one if it is at least half: a shoulder plane through the chest is not the
      // arm's section), the site is the first one down the bone that holds the smallest ball with
      // min_wall around it (a plane at the jaw line has a wide loop, but the neck just below it is
      // thin and off-centre); failing that, the one holding the largest ball.
      std::vector<Eigen::Vector3d> at;
      for (double t : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}) at.push_back(origin[j] + t * len * dir[j]);
      at.push_back(facts[j].sphere.centre);
      struct Candidate {
        CrossSection cs;
        double ratio = 0;
      };
      std::vector<Candidate> cands;
      for (const auto& x : at) {
        auto cs = cross_section(V, F, x, dir[j]);
        if (!cs.found) continue;
        int on = 0;
        for (const auto& q : cs.loop) on += descends(dom[vindex.nearest(q).first], j);
        const double ratio = double(on) / cs.loop.size();
        cands.push_back({std::move(cs), ratio});
      }
      double top_ratio = 0;
      for (const auto& c : cands) top_ratio = std::max(top_ratio, c.ratio);
      const double need_ratio = top_ratio >= 0.9 ? 0.9 : top_ratio;
      JointSite& site = sites[j];
      site.normal = dir[j];
      auto wall_at = [&](const Eigen::Vector3d& point, double r) {
        JointSite st = site;
        st.point = point;
        st.radius = r;
        return surface_index.distance(joint_centre(st, o.joint)) - r - d - o.joint.bump_radius;
      };
      auto ball_at = [&](const CrossSection& cs) {
        double r = o.ball_fill * (cs.inradius - d - o.joint.bump_radius - o.min_wall_mm);
        while (r >= o.min_ball_radius_mm && wall_at(cs.centroid, r) < o.min_wall_mm) r *= 0.92;
        return r;
      };
      CrossSection best;
      double R = 0;
      if (top_ratio >= 0.5)
        for (const auto& c : cands) {
          if (c.ratio + 1e-9 < need_ratio) continue;
          const double r = ball_at(c.cs);
          if (!best.found || r > R + 1e-9) {
            best = c.cs;
            R = r;
          }
          if (R >= o.min_ball_radius_mm) break;
        }
      site.point = best.found ? best.centroid : origin[j];
      r_secs[j] = best.inradius;
      auto wall_for = [&](double r) { return wall_at(site.point, r); };
      if (o.trace)
        trace(o.trace, "site %s label=%s crit=%d found=%d ratio=%.2f inr=%.2f R=%.2f wall(R)=%.2f pt=%.1f,%.1f,%.1f",
              skel.joints[j].name.c_str(), skel.joints[j].label.c_str(), int(facts[j].critical), int(best.found), top_ratio,
              best.inradius, R, wall_for(std::max(R, 0.1)), site.point.x(), site.point.y(), site.point.z());
      if (R < o.min_ball_radius_mm || !best.found) {
        // A part boundary whose joint has no room (a thigh merged into the flank) moves down to
        // the next joint of the part, as long as there is one.
        const auto kids = children(j);
        if (facts[j].critical && !facts[j].user && !kids.empty()) {
          const int k = kids.front();
          facts[k].critical = true;
          facts[k].part = facts[j].part;
          decisions[k].keep = true;
          decisions[k].reason = "critical: boundary of part " + facts[j].part + ", moved down from " +
                                skel.joints[j].name + " (no room there)";
          facts[j].critical = false;
          decisions[j].keep = false;
          decisions[j].reason = "critical joint without room for a mechanism; the boundary moves to " + skel.joints[k].name;
          continue;
        }
        if (forced(j))
          return bad_input("", "joint " + skel.joints[j].name + ": at " + fmt("%.0f mm", o.height_mm) +
                                   (best.found ? " its section leaves no room for a " : " no section of its own along its bone holds a ") +
                                   fmt("%.1f mm ball with %.1f mm walls", o.min_ball_radius_mm, o.min_wall_mm) +
                                   "; raise --height-mm (kept because: " + decisions[j].reason + ")");
        decisions[j].keep = false;
        decisions[j].reason = best.found ? "rule 3: its section (inradius " + fmt("%.1f mm", best.inradius) +
                                               ") leaves no room for a " +
                                               fmt("%.1f mm ball with %.1f mm walls", o.min_ball_radius_mm, o.min_wall_mm)
                                         : std::string("rule 3: no cross-section of its own along its bone");
        continue;
      }
      site.radius = R;
      site.gap = std::max(d, 0.15 * R);
      walls[j] = wall_for(R);
    }
    for (int j = 0; j < J; ++j) {  // symmetric pairs stay together
      const int m = facts[j].mirror;
      if (m >= 0 && !decisions[j].keep && decisions[m].keep && !forced(m) && skel.joints[m].parent >= 0) {
        decisions[m].keep = false;
        decisions[m].reason = decisions[j].reason + " (with its mirror " + skel.joints[j].name + ")";
      }
    }
    for (const auto& [n, t] : o.joint_types) {
      const int j = skel.find(n);
      if (!decisions[j].keep)
        return bad_input("", "--joint " + n + ": the joint is removed (" + decisions[j].reason + "); keep it with --keep-joint");
    }
    // A cut that swallows its parent piece means two kept joints closer than their pieces
    // (rule 1 measured on the actual cut): the child joint is removed and the cut redone.
    std::vector<int> joint_piece;
    std::vector<int> kept;
    Result<std::vector<Mesh>> pieces = std::vector<Mesh>{};
    for (int attempt = 0;; ++attempt) {
    res.pieces.clear();
    res.joints.clear();
    res.dropped_volume = 0;
    joint_piece.assign(J, 0);
    kept.clear();
    // Pieces: one per kept joint, roots share piece 0.
    res.pieces.push_back({});
    res.pieces[0].name = "torso";
    res.joints.resize(J);
    for (int j = 0; j < J; ++j) {
      auto& fj = res.joints[j];
      fj.name = skel.joints[j].name;
      fj.label = skel.joints[j].label;
      fj.keep = decisions[j].keep;
      fj.reason = decisions[j].reason;
      fj.rho = facts[j].rho;
      fj.sphere = facts[j].sphere;
      fj.section_area = facts[j].section_area;
      const int p = skel.joints[j].parent;
      if (p < 0) {
        joint_piece[j] = 0;
        if (res.pieces[0].joint < 0) res.pieces[0].joint = j;
        fj.piece = 0;
        continue;
      }
      if (decisions[j].keep) {
        joint_piece[j] = static_cast<int>(res.pieces.size());
        FabricatedPiece pc;
        pc.name = fj.name;
        pc.joint = j;
        pc.parent = joint_piece[p];
        fj.piece = joint_piece[j];
        fj.parent_piece = joint_piece[p];
        fj.site = sites[j];
        fj.wall = walls[j];
        res.pieces.push_back(pc);
        kept.push_back(j);
      } else {
        joint_piece[j] = joint_piece[p];
      }
    }
    const std::vector<int> owner = vertex_owner(input.weights, joint_piece, static_cast<int>(V.rows()));
    std::vector<PieceCut> cuts;
    Mesh surface;
    surface.V = V;
    surface.F = F;
    for (int j : kept) {
      const auto& fj = res.joints[j];
      PieceCut c;
      c.child = fj.piece;
      c.parent = fj.parent_piece;
      c.point = fj.site.point;
      c.normal = fj.site.normal;
      c.gap = fj.site.gap;
      c.reach = std::max(2.0 * r_secs[j], 3.0);
      cuts.push_back(c);
    }
    int failed = -1;
    pieces = cut_pieces(surface, owner, cuts, {.trace = o.trace}, &res.dropped_volume, &failed);
    if (pieces || failed < 0 || attempt > J) break;
    const int j = res.pieces[cuts[failed].child].joint;
    decisions[j].keep = false;
    decisions[j].reason = "rule 1: its piece and its parent's overlap at the cut (" +
                          res.pieces[cuts[failed].parent].name + ")";
    }
    // Joint types from the relative rotations over the motion samples.
    auto globals = [&](const Pose& p) { return global_transforms(skel, p); };
    std::vector<std::vector<Eigen::Matrix4d>> motion_G, key_G;
    for (const auto& p : motion) motion_G.push_back(globals(p));
    for (const auto& p : key) key_G.push_back(globals(p));
    auto relative = [&](const std::vector<Eigen::Matrix4d>& G, int j) -> Eigen::Matrix3d {
      const int pj = res.pieces[res.joints[j].parent_piece].joint;
      const Eigen::Matrix3d Mp = rotation_part(G[pj] * rest_G[pj].inverse());
      const Eigen::Matrix3d Mj = rotation_part(G[j] * rest_G[j].inverse());
      return Mp.transpose() * Mj;
    };
    for (const auto& [n, p] : o.pins) {  // pins override the estimate, --joint overrides both
      const int j = skel.find(n);
      if (j < 0) return bad_input("", "pins: no joint named '" + n + "'");
      if (!decisions[j].keep)
        return bad_input("", "pins on " + n + ": the joint is removed (" + decisions[j].reason + "); keep it with --keep-joint");
    }
    for (int j : kept) {
      auto& fj = res.joints[j];
      std::vector<Eigen::Matrix3d> rots;
      for (const auto& G : motion_G) rots.push_back(relative(G, j));
      fj.mechanism = estimate_joint_type(rots, o.type);
      if (auto it = o.pins.find(fj.name); it != o.pins.end()) {
        auto pm = joint_from_pins(fj.site.point, fj.site.normal, it->second);
        if (!pm) return bad_input("", "pins on " + fj.name + ": " + pm.error().message);
        fj.mechanism = *pm;
      }
      if (auto it = o.joint_types.find(fj.name); it != o.joint_types.end()) {
        fj.mechanism.type = it->second;
        fj.mechanism.user_set = true;
      }
      // A hinge needs an axis across the bone; a twist about the bone is left to a ball.
      if (fj.mechanism.type == JointType::Hinge && std::abs(fj.mechanism.axis.dot(fj.site.normal)) > 0.7 && !fj.mechanism.user_set)
        fj.mechanism.type = JointType::Ball;
      fj.site.type = fj.mechanism.type;
      fj.site.axis = fj.mechanism.axis;
      if (std::abs(fj.site.axis.dot(fj.site.normal)) > 0.99) fj.site.axis = fj.site.normal.unitOrthogonal();
      fj.centre = joint_centre(fj.site, o.joint);
    }

    if (!pieces) return pieces.error();
    lap("skeleton+cut");
    step_starts(0.45, "joints");
    for (size_t i = 0; i < pieces->size(); ++i)
      trace(o.trace, "piece %zu %s faces %ld", i, res.pieces[i].name.c_str(), (long)(*pieces)[i].F.rows());
    for (int j : kept) {
      auto& fj = res.joints[j];
      if (auto st = joint_geometry((*pieces)[fj.parent_piece], (*pieces)[fj.piece], fj.site, o.joint); !st) {
        Error e = st.error();
        e.message = "joint " + fj.name + ": " + e.message;
        return e;
      }
    }
    lap("joints");
    step_starts(0.6, "balance");
    // Rigid piece poses: each piece turns about its mechanism's centre relative to its parent
    // (a hinge only about its axis), the torso with the root.
    auto piece_pose = [&](const std::vector<Eigen::Matrix4d>& G) {
      PiecePose T(res.pieces.size(), Eigen::Matrix4d::Identity());
      const int r = res.pieces[0].joint;
      T[0] = G[r] * rest_G[r].inverse();
      for (size_t i = 1; i < res.pieces.size(); ++i) {
        const int j = res.pieces[i].joint;
        const auto& fj = res.joints[j];
        Eigen::Matrix3d Q = relative(G, j);
        if (fj.mechanism.type == JointType::Hinge) {
          const Eigen::Vector3d a = (fj.site.axis - fj.site.axis.dot(fj.site.normal) * fj.site.normal).normalized();
          // Twist angle about a (swing-twist decomposition).
          Eigen::Quaterniond q(Q);
          const Eigen::Vector3d pr = q.vec().dot(a) * a;
          Eigen::Quaterniond tw(q.w(), pr.x(), pr.y(), pr.z());
          tw.normalize();
          Q = tw.toRotationMatrix();
        }
        Eigen::Matrix4d L = Eigen::Matrix4d::Identity();
        L.topLeftCorner<3, 3>() = Q;
        T[i] = T[res.pieces[i].parent] * translation(fj.centre) * L * translation(-fj.centre);
      }
      return T;
    };
    // Each pose first as designed, resting on its lowest points (tipped only until they span a
    // polygon), for the carving to balance; a pose carving cannot balance then comes to rest as
    // the print would on a table (settle_pose), and the balance is redone with that stance.
    std::vector<MassProperties> mps;
    std::vector<PiecePose> settled_poses;
    std::vector<Settled> settled;
    double total = 0;
    for (const auto& pc : *pieces) {
      mps.push_back(mass_properties(pc.V, pc.F));
      total += mps.back().volume;
    }
    for (const auto& G : key_G) {
      PiecePose T = piece_pose(G);
      MatrixX3d P;
      Eigen::Vector3d com = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < pieces->size(); ++i) {
        const Mesh& m = (*pieces)[i];
        MatrixX3d Q = (m.V * T[i].topLeftCorner<3, 3>().transpose()).rowwise() + T[i].topRightCorner<3, 1>().transpose();
        MatrixX3d both(P.rows() + Q.rows(), 3);
        both << P, Q;
        P = std::move(both);
        com += mps[i].volume * (T[i].topLeftCorner<3, 3>() * mps[i].centroid + T[i].topRightCorner<3, 1>());
      }
      SettleOptions so;
      so.contact_tolerance = o.balance.contact_tolerance;
      SettleOptions designed = so;
      designed.until_polygon = true;
      const Settled sd = settle_pose(P, com / total, designed);
      const Settled st = settle_pose(P, com / total, so);
      PiecePose Td = T, Ts = T;
      for (auto& t : Td) t = sd.transform * t;
      for (auto& t : Ts) t = st.transform * t;
      res.piece_poses.push_back(Td);
      res.tilt_deg.push_back(sd.tilt_deg);
      settled_poses.push_back(Ts);
      settled.push_back(st);
    }
    auto bo = o.balance;
    bo.min_wall = o.min_wall_mm;
    {
      auto first = balance_poses(*pieces, res.piece_poses, bo);
      if (!first) return first.error();
      bool redo = false;
      for (int k : first->failing) {
        if (!settled[k].ok)
          return bad_input("", "pose " + std::to_string(res.pose_ids[k]) + " (" + res.pose_names[k] +
                                   ") does not stand as designed (margin " + fmt("%.1f mm", first->poses[k].margin_after) +
                                   " after carving) and only rests after tipping " + fmt("%.0f degrees", settled[k].tilt_deg) +
                                   "; drop it with --drop-pose");
        if (settled[k].tilt_deg > res.tilt_deg[k] + 1e-9) {
          res.piece_poses[k] = settled_poses[k];
          res.tilt_deg[k] = settled[k].tilt_deg;
          redo = true;
        }
      }
      if (!redo) res.balance = std::move(*first);
    }
    if (o.trace)
      for (size_t k = 0; k < res.piece_poses.size(); ++k)
        for (size_t i = 0; i < res.pieces.size(); ++i)
          trace(o.trace, "pose %zu piece %zu (%s)\n%s", k, i, res.pieces[i].name.c_str(),
                [&] { std::ostringstream ss; ss << res.piece_poses[k][i]; return ss.str(); }().c_str());
    if (res.balance.poses.empty()) {
      auto bal = balance_poses(*pieces, res.piece_poses, bo);
      if (!bal) return bal.error();
      res.balance = std::move(*bal);
    }
    if (o.trace)
      for (const auto& pb : res.balance.poses) {
        std::string support;
        char q_text[48];
        for (const auto& q : pb.support) {
          std::snprintf(q_text, sizeof q_text, " (%.1f %.1f)", q.x(), q.y());
          support += q_text;
        }
        trace(o.trace, "support (%zu):%s", pb.support.size(), support.c_str());
        trace(o.trace, " com %.1f %.1f %.1f margin %.1f -> %.1f", pb.com_before.x(), pb.com_before.y(),
              pb.com_before.z(), pb.margin_before, pb.margin_after);
      }
    lap("balance");
    step_starts(0.7, "carve");
    if (!res.balance.failing.empty()) {
      std::string names, margins;
      for (int k : res.balance.failing) {
        names += (names.empty() ? "" : ", ") + std::to_string(res.pose_ids[k]) + " (" + res.pose_names[k] + ")";
        margins += (margins.empty() ? "" : ", ") + fmt("%.1f mm", res.balance.poses[k].margin_after);
      }
      return bad_input("", "poses " + names + " cannot stand even after carving (margins " + margins +
                               ", need " + fmt("%.1f mm", bo.min_margin) + "); drop them with --drop-pose");
    }
    std::vector<std::pair<int, Mesh>> uncarved;  // (piece, before carving), for the wall measure
    for (size_t i = 0; i < res.balance.voids.size() && i < pieces->size(); ++i) {
      if (res.balance.voids[i].F.rows() == 0) continue;
      uncarved.emplace_back(static_cast<int>(i), (*pieces)[i]);
      auto carved = solid_boolean((*pieces)[i], res.balance.voids[i], BooleanOp::Difference);
      if (!carved) return carved.error();
      (*pieces)[i] = std::move(*carved);
    }
    lap("carve");
    step_starts(0.85, "measure");
    // Measurements and checks.
    res.min_clearance = std::numeric_limits<double>::infinity();
    res.min_wall = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < res.pieces.size(); ++i) {
      std::string why;
      if (!is_valid_solid((*pieces)[i], &why)) {
        if (o.trace)
          for (const auto& c : split_components((*pieces)[i]))
            trace(o.trace, "component %ld faces volume %g valid %d", (long)c.F.rows(),
                  mass_properties(c.V, c.F).volume, int(is_valid_solid(c)));
        return internal_error("", "piece " + res.pieces[i].name + " is not a valid solid: " + why);
      }
      res.pieces[i].mesh = std::move((*pieces)[i]);
      res.pieces[i].volume = mass_properties(res.pieces[i].mesh.V, res.pieces[i].mesh.F).volume;
    }
    for (int j : kept) {
      auto& fj = res.joints[j];
      // The mechanism's own surfaces (ball or knuckle and pin against socket), and apart from it
      // the closest approach of the two pieces anywhere near the joint (a crease of the input
      // surface, such as an armpit, can bring them closer than the clearance).
      fj.clearance = surface_gap(res.pieces[fj.piece].mesh, res.pieces[fj.parent_piece].mesh, fj.centre,
                                 fj.site.radius + o.joint.bump_radius + 2 * d);
      fj.piece_gap = surface_gap(res.pieces[fj.piece].mesh, res.pieces[fj.parent_piece].mesh, fj.centre,
                                 3 * fj.site.radius + 4 * d);
      res.min_clearance = std::min(res.min_clearance, fj.clearance);
      res.min_wall = std::min(res.min_wall, fj.wall);
      // A gap below the clearance prints fused: refuse rather than write a joint that cannot move.
      const double gap = std::min(fj.clearance, fj.piece_gap);
      if (gap < d - 1e-6)
        return internal_error("", "joint " + fj.name + ": the printed gap around its " + to_string(fj.mechanism.type) +
                                      " is " + fmt("%.3f mm", gap) + ", below the clearance " + fmt("%.2f mm", d) +
                                      " (the mechanism does not fit between its two pieces); try --joint " + fj.name +
                                      "=ball|hinge or a larger --height-mm");
    }
    for (const auto& [piece, T] : uncarved) {
      // Void to outer surface (the piece before carving). Voxel corners are the void's extreme
      // points; exact distances for those the nearest-vertex bound cannot rule out.
      const Mesh& void_mesh = res.balance.voids[piece];
      const PointIndex tv(T.V);
      const ClosestPointIndex to_surface(T.V, T.F);
      double max_edge = 0;
      for (int f = 0; f < T.F.rows(); ++f)
        for (int e = 0; e < 3; ++e) max_edge = std::max(max_edge, (T.V.row(T.F(f, e)) - T.V.row(T.F(f, (e + 1) % 3))).norm());
      std::vector<std::pair<double, int>> bound;
      for (int i = 0; i < void_mesh.V.rows(); ++i)
        bound.emplace_back(std::sqrt(tv.nearest(void_mesh.V.row(i).transpose()).second), i);
      std::sort(bound.begin(), bound.end());
      double w = std::numeric_limits<double>::infinity();
      for (size_t n = 0; n < bound.size() && n < 4000; ++n) {
        if (bound[n].first - max_edge > w) break;
        const Eigen::Vector3d q = void_mesh.V.row(bound[n].second).transpose();
        w = std::min(w, to_surface.distance(q));
      }
      res.min_wall = std::min(res.min_wall, w);
    }
    for (size_t k = 0; k < res.piece_poses.size(); ++k) {
      Mesh all;
      for (size_t i = 0; i < res.pieces.size(); ++i) {
        Mesh m;
        m.F = res.pieces[i].mesh.F;
        const Eigen::Matrix4d& T = res.piece_poses[k][i];
        m.V = (res.pieces[i].mesh.V * T.topLeftCorner<3, 3>().transpose()).rowwise() + T.topRightCorner<3, 1>().transpose();
        m.V.col(1).array() += res.balance.poses[k].ground_shift;
        append_mesh(all, m);
      }
      res.posed.push_back(std::move(all));
    }
    lap("measure");
    return res;
  }
}
}  // namespace

Result<FabricationResult> fabricate_model(const RiggedModel& input, const PoseSet& poses, const FabricateOptions& o) {
  auto r = guard("", [&] { return fabricate_impl(input, poses, o); });
  if (!r) return r.error();
  return std::move(r.value());
}

}  // namespace chimera
