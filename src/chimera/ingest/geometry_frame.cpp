// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/geometry_frame.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "chimera/core/convex_polygon.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/rig/guess_class.hpp"

namespace chimera {

namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

// Signed distance from q to the boundary of the convex polygon (positive inside); a hull of one
// or two points has no inside.
double signed_hull_distance(const std::vector<Vec2>& hull, const Vec2& q) {
  return hull.empty() ? -1e300 : signed_distance_to_convex_polygon(hull, q);
}

// One candidate ground: its contacts and how stably the shape rests on them.
struct Ground {
  Vec3 up = Vec3::UnitY();
  double margin = -1e300;  // centroid's signed distance inside the contact hull, / size
  double extent = 0.0;     // along up, / size
  double score = -1e300;
  int contacts = 0;
};

struct Shape {
  const MatrixX3d& V;
  Vec3 centroid;
  Vec3 left;   // unit symmetry normal
  double size;
};

Ground score_ground(const Shape& s, const Vec3& up, double band) {
  Ground g;
  g.up = up;
  const Vec3 fwd = s.left.cross(up).normalized();
  const Eigen::VectorXd h = s.V * up;
  const double lo = h.minCoeff(), hi = h.maxCoeff();
  g.extent = (hi - lo) / s.size;
  std::vector<Vec2> pts;
  for (int i = 0; i < h.size(); ++i)
    if (h[i] - lo < band * s.size) {
      const Vec3 v = s.V.row(i).transpose();
      pts.emplace_back(v.dot(s.left), v.dot(fwd));
    }
  g.contacts = static_cast<int>(pts.size());
  const std::vector<Vec2> hull = convex_hull_2d(std::move(pts));
  g.margin = signed_hull_distance(hull, Vec2(s.centroid.dot(s.left), s.centroid.dot(fwd))) / s.size;
  // A positive margin counts more on a tall extent; a negative one (tipping over) is not
  // forgiven by it.
  g.score = g.margin > 0 ? g.margin * g.extent : g.margin;
  return g;
}

// Turns up to the ground plane of its contacts: the plane of least squares through the contact
// vertices (the soles), repeated as the contact set follows. Contacts that do not span a plane
// (round feet in a row) leave up as it is.
Vec3 refine_up(const Shape& s, Vec3 up, const GeometryFrameOptions& o) {
  for (int it = 0; it < o.refine_iterations; ++it) {
    const Eigen::VectorXd h = s.V * up;
    const double lo = h.minCoeff();
    Vec3 mean = Vec3::Zero();
    int n = 0;
    for (int i = 0; i < h.size(); ++i)
      if (h[i] - lo < o.contact_band * s.size) mean += s.V.row(i).transpose(), ++n;
    if (n < 3) break;
    mean /= n;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i = 0; i < h.size(); ++i)
      if (h[i] - lo < o.contact_band * s.size) {
        const Vec3 d = s.V.row(i).transpose() - mean;
        cov += d * d.transpose() / n;
      }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    if (!(es.eigenvalues()[1] > std::pow(0.02 * s.size, 2))) break;
    Vec3 next = es.eigenvectors().col(0).normalized();
    if (next.dot(up) < 0) next = -next;
    const bool done = (next - up).norm() < 1e-9;
    up = next;
    if (done) break;
  }
  return up;
}

// Toes point forward: per side of the symmetry plane, the sole's centroid against the centroid of
// the cross-section just above it (the ankle sits over the heel). Positive along `fwd` when the
// feet point that way; in units of the size.
double toe_cue(const Shape& s, const Vec3& up, const Vec3& fwd, double offset, double band) {
  const Eigen::VectorXd h = s.V * up;
  const double lo = h.minCoeff();
  double cue = 0.0;
  for (int side = -1; side <= 1; side += 2) {
    Vec3 sole = Vec3::Zero(), ankle = Vec3::Zero();
    int ns = 0, na = 0;
    for (int i = 0; i < h.size(); ++i) {
      const Vec3 v = s.V.row(i).transpose();
      if (side * (v.dot(s.left) - offset) <= 0) continue;
      const double y = (h[i] - lo) / s.size;
      if (y < band) sole += v, ++ns;
      else if (y > 2 * band && y < 3 * band) ankle += v, ++na;
    }
    if (ns && na) cue += (sole / ns - ankle / na).dot(fwd) / s.size;
  }
  return cue;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

Eigen::Matrix3d frame_rows(const Vec3& left, const Vec3& up) {
  Eigen::Matrix3d R;
  R.row(0) = left.transpose();
  R.row(1) = up.transpose();
  R.row(2) = left.cross(up).transpose();  // Z = X x Y, so that X = Y x Z
  return R;
}

double best_score(const ClassGuess& g, int* cls) {
  const int b = static_cast<int>(std::min_element(g.score, g.score + 3) - g.score);
  if (cls) *cls = b;
  return g.score[b];
}

}  // namespace

MatrixX3d place_in_frame(const MatrixX3d& V, const Eigen::Matrix3d& R) {
  MatrixX3d out = V * R.transpose();
  if (out.rows() == 0) return out;
  const Box b = bounding_box(out);
  const Eigen::RowVector3d shift(0.5 * (b.min.x() + b.max.x()), b.min.y(), 0.5 * (b.min.z() + b.max.z()));
  out.rowwise() -= shift;
  return out;
}

Result<GeometryFrame> geometry_frame(const MatrixX3d& V, const MatrixX3i& F, const GeometryFrameOptions& o) {
  if (V.rows() < 4 || F.rows() < 4) return bad_input("", "mesh is empty or too small for a frame");
  if (!V.allFinite()) return bad_input("", "mesh has non-finite vertex positions");
  const bool debug = static_cast<bool>(o.trace);
  GeometryFrame out;

  // 1. The left/right axis.
  const SymmetryResult sym = detect_symmetry(V, F, Skeleton{}, o.symmetry);
  out.symmetry_error = sym.relative_error;
  Vec3 centroid = volume_centroid(V, F);
  if (!centroid.allFinite()) centroid = V.colwise().mean().transpose();
  double size = 0;
  for (int i = 0; i < V.rows(); ++i) size = std::max(size, (V.row(i).transpose() - centroid).norm());
  size *= 2;
  if (!(size > 0)) return bad_input("", "mesh has no extent");
  const Vec3 n = sym.plane.normal.normalized();
  const Shape shape{V, centroid, n, size};

  // 2. Up: sweep the symmetry plane.
  int ax = 0;
  n.cwiseAbs().minCoeff(&ax);
  const Vec3 a = n.cross(Vec3::Unit(ax)).normalized();
  const Vec3 b = n.cross(a).normalized();
  const int steps = std::max(8, static_cast<int>(std::lround(360.0 / std::max(o.sweep_step_deg, 1e-3))));
  std::vector<Ground> grounds(steps);
  int best = 0;
  for (int k = 0; k < steps; ++k) {
    const double th = 2 * M_PI * k / steps;
    grounds[k] = score_ground(shape, std::cos(th) * a + std::sin(th) * b, o.contact_band);
    if (grounds[k].score > grounds[best].score) best = k;
  }
  const Ground& g0 = grounds[best];
  double runner_up = -1e300;
  for (const Ground& g : grounds)
    if (angle_deg(g.up, g0.up) >= o.distinct_deg) runner_up = std::max(runner_up, g.score);
  out.ground_confidence = g0.score > 0 ? std::clamp((g0.score - std::max(runner_up, 0.0)) / g0.score, 0.0, 1.0) : 0.0;
  out.ground_margin = g0.margin;
  out.contacts = g0.contacts;
  if (debug)
    for (int k = 0; k < steps; k += std::max(1, steps / 72))
      trace(o.trace, "frame: theta %5.1f up (%6.3f %6.3f %6.3f) margin %7.4f extent %5.3f score %7.4f contacts %d",
                   360.0 * k / steps, grounds[k].up.x(), grounds[k].up.y(), grounds[k].up.z(), grounds[k].margin,
                   grounds[k].extent, grounds[k].score, grounds[k].contacts);

  Vec3 up = refine_up(shape, g0.up, o);
  out.refine_deg = angle_deg(up, g0.up);
  if (out.refine_deg > o.max_refine_deg) up = g0.up;
  // The ground decides up; the mirror plane, turned to be vertical, decides left.
  const Vec3 left = (n - n.dot(up) * up).normalized();

  // 3. Forward sign by the rig: frame 0 has left = +n, frame 1 is its half turn about Y.
  const Eigen::Matrix3d R0 = frame_rows(left, up);
  const Eigen::Matrix3d R1 = frame_rows(-left, up);
  const MatrixX3d V0 = place_in_frame(V, R0);
  Result<CurveSkeleton> cs0 = curve_skeleton(V0, F, o.skeleton);
  if (!cs0) return cs0.error();
  MatrixX3d V1 = V0;
  CurveSkeleton cs1 = *cs0;
  for (int c : {0, 2}) {
    V1.col(c) = -V1.col(c);
    cs1.P.col(c) = -cs1.P.col(c);
    cs1.surface.col(c) = -cs1.surface.col(c);
  }
  GuessClassOptions go;
  Result<ClassGuess> q0 = guess_class(V0, F, *cs0, go);
  Result<ClassGuess> q1 = guess_class(V1, F, cs1, go);
  if (!q0 && !q1) return q0.error();
  // Rig and toes together: the rig separates the signs of quadrupeds and birds clearly (head and
  // tail) but hardly a biped's (front and back are alike but for the feet), the toes the reverse.
  const double toes = toe_cue(shape, up, R0.row(2).transpose(), sym.plane.offset, o.contact_band);
  int c0 = 0, c1 = 0;
  const double s0 = q0 ? best_score(*q0, &c0) - o.toe_weight * toes : 1e300;
  const double s1 = q1 ? best_score(*q1, &c1) + o.toe_weight * toes : 1e300;
  const bool second = s1 < s0;
  const ClassGuess& win = second ? *q1 : *q0;
  out.rotation = second ? R1 : R0;
  out.score[0] = std::min(s0, s1);
  out.score[1] = std::max(s0, s1);
  out.guessed = win.character_class;
  out.skeleton = second ? std::move(cs1) : std::move(*cs0);
  if (out.score[1] >= 1e300) out.score[1] = out.score[0] + 1e3;
  out.sign_confidence = 1.0 - std::exp(-(out.score[1] - out.score[0]) / std::max(o.sign_scale, 1e-12));
  // A mirror residual of a few per cent of the diagonal is already a poor plane.
  const double sym_conf = std::clamp(1.0 - sym.relative_error / 0.05, 0.0, 1.0);
  out.confidence = out.ground_confidence * out.sign_confidence * sym_conf;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "up from %d contacts (margin %.3f, ground confidence %.2f, refined %.1f deg), "
                "forward by the %s rig (score %.2f vs %.2f)",
                out.contacts, out.ground_margin, out.ground_confidence, out.refine_deg,
                to_string(out.guessed), out.score[0], out.score[1]);
  out.reason = buf;
  if (debug) {
    trace(o.trace, "frame: toe cue %.4f (frame 0 forward)", toes);
    trace(o.trace, "frame: sym normal (%.3f %.3f %.3f) err %.4f", n.x(), n.y(), n.z(), sym.relative_error);
    trace(o.trace, "frame: swept up (%.3f %.3f %.3f) refined (%.3f %.3f %.3f)", g0.up.x(), g0.up.y(),
                 g0.up.z(), up.x(), up.y(), up.z());
    for (int k = 0; k < 2; ++k) {
      const Result<ClassGuess>& q = k ? q1 : q0;
      if (q)
        trace(o.trace, "frame: sign %d scores %.3f %.3f %.3f embed %.3f %.3f %.3f feet %d", k, q->score[0],
                     q->score[1], q->score[2], q->embed_cost[0], q->embed_cost[1], q->embed_cost[2], q->feet);
    }
    trace(o.trace, "frame: %s", out.reason.c_str());
  }
  return out;
}

}  // namespace chimera
