// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/label_joints.hpp"

#include "chimera/ingest/parse_joint_name.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

namespace chimera {

namespace {

using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// Geometry

struct Tree {
  int n = 0;
  std::vector<int> parent;
  std::vector<std::vector<int>> kids;
  std::vector<Vector3d> P;  // rest positions, model space

  std::vector<int> subtree(int r) const {
    std::vector<int> out{r};
    for (size_t i = 0; i < out.size(); ++i)
      for (int c : kids[out[i]]) out.push_back(c);
    return out;
  }
  Vector3d centroid(const std::vector<int>& js) const {
    Vector3d c = Vector3d::Zero();
    for (int j : js) c += P[j];
    return c / std::max<size_t>(1, js.size());
  }
};

struct LimbPair {
  int attach = -1;
  int a = -1, b = -1;                // subtree roots; a on the +n side of the mirror axis
  std::vector<int> sa, sb;           // their subtrees
  Vector3d dir = Vector3d::Zero();   // attach -> far end, mean of both sides
  double length = 0;
  bool ground = false;
};

struct Geometric {
  bool ok = false;                   // limbs and an up direction were found
  std::vector<JointKind> part;            // Arm = upper limb, Leg = ground limb (hind), ForeLeg = front ground limb
  std::vector<char> side;
  Vector3d up = Vector3d::Zero(), left = Vector3d::Zero();
  CharacterClass guess = CharacterClass::Unknown;
  double lean_deg = 0;
  double forward_evidence = 0;       // |cue . forward| over the cue's size: how sure the facing is
};

// Largest distance of a subtree's joints, reflected in the plane (n, m), to the other's joints.
double mirror_residual(const Tree& t, const std::vector<int>& sa, const std::vector<int>& sb, const Vector3d& n,
                       const Vector3d& m) {
  double worst = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& from = pass == 0 ? sa : sb;
    const auto& to = pass == 0 ? sb : sa;
    for (int i : from) {
      const Vector3d r = t.P[i] - 2.0 * (t.P[i] - m).dot(n) * n;
      double best = std::numeric_limits<double>::infinity();
      for (int k : to) best = std::min(best, (t.P[k] - r).norm());
      worst = std::max(worst, best);
    }
  }
  return worst;
}

// A midline subtree off the torso: its root, the torso joint it hangs from, its farthest joint
// and that distance, and whether it branches (jaws, ears, eyes).
struct Appendage {
  int root, attach, far;
  double len;
  bool branches;
};

// The appendages of the torso at least 8% of the extent H long (limb joints excluded).
std::vector<Appendage> appendages(const Tree& t, const std::vector<char>& torso, const std::vector<char>& in_limb, double H) {
  std::vector<Appendage> apps;
  for (int j = 0; j < t.n; ++j) {
    if (!torso[j]) continue;
    for (int c : t.kids[j]) {
      if (torso[c] || in_limb[c]) continue;
      Appendage a{c, j, c, 0, false};
      for (int k : t.subtree(c)) {
        if ((t.P[k] - t.P[j]).norm() > a.len) a.len = (t.P[k] - t.P[j]).norm(), a.far = k;
        if (t.kids[k].size() >= 2) a.branches = true;
      }
      if (a.len >= 0.08 * H) apps.push_back(a);
    }
  }
  return apps;
}

// The head appendage's chain to its far end: neck joints first, the head from the last-but-one
// joint or the first branching (jaw, ears), whichever comes first.
void label_head_chain(const Tree& t, const Appendage& a, Geometric& g) {
  std::vector<int> chain;
  for (int k = a.far; k != a.attach; k = t.parent[k]) chain.push_back(k);
  std::reverse(chain.begin(), chain.end());
  const int last = static_cast<int>(chain.size()) - 1;
  int start = last - 1;
  for (int i2 = 0; i2 < last; ++i2)
    if (t.kids[chain[i2]].size() >= 2) { start = std::min(start, i2); break; }
  start = last == 0 ? 0 : std::clamp(start, 1, last);
  for (int i2 = 0; i2 < start; ++i2) g.part[chain[i2]] = JointKind::Neck;
  g.part[chain[start]] = JointKind::Head;
  for (int i2 = start + 1; i2 <= last; ++i2) g.part[chain[i2]] = JointKind::Head;
  if (start > 0 && g.part[a.root] == JointKind::None) g.part[a.root] = JointKind::Neck;
}

// The forward cue: perpendicular to up and the mirror axis n, from the ground limbs' toes, the
// head (pointing forward) and the tails (pointing back); its direction is the facing.
Vector3d forward_cue(const Tree& t, const std::vector<LimbPair>& pairs, const std::vector<Appendage>& apps, int head,
                     const Vector3d& n, const Vector3d& up, double H) {
  Vector3d cue = Vector3d::Zero();
  auto add_cue = [&](Vector3d v) {
    v -= v.dot(n) * n;
    v -= v.dot(up) * up;
    if (v.norm() > 1e-9 * H) cue += v.normalized() * std::min(1.0, v.norm() / (0.05 * H));
  };
  for (const auto& lp : pairs) {
    if (!lp.ground) continue;
    for (const auto* s : {&lp.sa, &lp.sb}) {
      // The toe: the chain's lowest leaf against its parent.
      int toe = -1;
      for (int k : *s)
        if (t.kids[k].empty() && (toe < 0 || t.P[k].dot(up) < t.P[toe].dot(up))) toe = k;
      if (toe >= 0 && t.parent[toe] >= 0) add_cue(t.P[toe] - t.P[t.parent[toe]]);
    }
  }
  if (head >= 0) add_cue(t.P[apps[head].far] - t.P[apps[head].attach]);
  for (size_t i = 0; i < apps.size(); ++i)
    if (static_cast<int>(i) != head && head >= 0 &&
        (t.P[apps[i].far] - t.P[apps[i].attach]).dot(t.P[apps[head].far] - t.P[apps[head].attach]) < 0)
      add_cue(t.P[apps[i].attach] - t.P[apps[i].far]);
  return cue;
}

// Each mirror pair's side (by left) and part: an arm off the ground, else a leg, the ground pair
// attached farthest forward (fwd) a foreleg when there are two or more ground pairs. Returns the
// number of ground pairs.
int label_limb_pairs(const Tree& t, const std::vector<LimbPair>& pairs, const Vector3d& fwd, const Vector3d& left,
                      Geometric& g) {
  int ground_pairs = 0;
  for (const auto& lp : pairs) ground_pairs += lp.ground;
  double front = -std::numeric_limits<double>::infinity();
  int front_pair = -1;
  if (ground_pairs >= 2)
    for (size_t k = 0; k < pairs.size(); ++k)
      if (pairs[k].ground && t.P[pairs[k].attach].dot(fwd) > front)
        front = t.P[pairs[k].attach].dot(fwd), front_pair = static_cast<int>(k);
  for (size_t k = 0; k < pairs.size(); ++k) {
    const auto& lp = pairs[k];
    const char sa = (t.centroid(lp.sa) - t.centroid(lp.sb)).dot(left) > 0 ? 'L' : 'R';
    const char sb = sa == 'L' ? 'R' : 'L';
    const JointKind p = !lp.ground ? JointKind::Arm : static_cast<int>(k) == front_pair ? JointKind::ForeLeg : JointKind::Leg;
    g.part[lp.a] = p, g.side[lp.a] = sa;
    g.part[lp.b] = p, g.side[lp.b] = sb;
  }
  return ground_pairs;
}

// The class from the limbs: two ground pairs or more a quadruped; one, a biped, a bird when the
// pelvis-to-chest line leans more than bird_lean_deg from up (the chest: an arm pair's
// attachment, else the head's). Sets g.guess and g.lean_deg.
void guess_class_from_limbs(const Tree& t, const std::vector<LimbPair>& pairs, const std::vector<Appendage>& apps,
                            int head, int ground_pairs, const Vector3d& up, double H, const LabelOptions& o,
                            Geometric& g) {
  if (ground_pairs >= 2) {
    g.guess = CharacterClass::Quadruped;
  } else if (ground_pairs == 1) {
    Vector3d pelvis = Vector3d::Zero(), chest = Vector3d::Zero();
    bool have_chest = false;
    for (const auto& lp : pairs) {
      if (lp.ground) pelvis = t.P[lp.attach];
      else if (!have_chest) chest = t.P[lp.attach], have_chest = true;
    }
    if (!have_chest && head >= 0) chest = t.P[apps[head].attach], have_chest = true;
    if (have_chest && (chest - pelvis).norm() > 1e-9 * H) {
      const double c = std::clamp((chest - pelvis).normalized().dot(up), -1.0, 1.0);
      g.lean_deg = std::acos(c) * 180.0 / M_PI;
    }
    g.guess = g.lean_deg > o.bird_lean_deg ? CharacterClass::Bird : CharacterClass::Humanoid;
  }
}

// Up: limbs standing on the ground point down from where they attach. Each limb's downward
// direction (perpendicular to the mirror axis n) is tried; the one under which the most limb
// length reaches the lowest level (within ground_band of the extent H) wins, refined to the mean
// of the ground limbs' directions; those limbs are marked `ground`. Zero when no limb points down.
Vector3d ground_up(const Tree& t, const MatrixX3d& V, const LabelOptions& o, double H, const Vector3d& n,
                   std::vector<LimbPair>& pairs) {
  auto lowest = [&](const std::vector<int>& js, const Vector3d& u) {
    double m = std::numeric_limits<double>::infinity();
    for (int k : js) m = std::min(m, t.P[k].dot(u));
    return m;
  };
  std::vector<int> all(t.n);
  for (int j = 0; j < t.n; ++j) all[j] = j;
  auto ground_set = [&](const Vector3d& u, double* score) {
    double floor = lowest(all, u);
    for (int v = 0; v < V.rows(); ++v) floor = std::min(floor, V.row(v).dot(u));
    std::vector<int> gs;
    *score = 0;
    for (size_t k = 0; k < pairs.size(); ++k)
      if (std::min(lowest(pairs[k].sa, u), lowest(pairs[k].sb, u)) - floor < o.ground_band * H) {
        gs.push_back(static_cast<int>(k));
        *score += pairs[k].length;
      }
    return gs;
  };
  auto perp = [&](Vector3d v) { return Vector3d(v - v.dot(n) * n); };
  Vector3d up = Vector3d::Zero();
  double best = -1;
  for (const auto& lp : pairs) {
    const Vector3d d = perp(lp.dir);
    if (d.norm() < 0.3 * lp.length) continue;  // sideways (T-pose arms, spread wings)
    const Vector3d u = -d.normalized();
    double score;
    ground_set(u, &score);
    score += 1e-3 * std::max(0.0, -lp.dir.dot(u)) / H;  // ties: the straighter downward limb
    if (score > best) best = score, up = u;
  }
  if (best < 0) return Vector3d::Zero();
  {
    double score;
    const auto gs = ground_set(up, &score);
    Vector3d sum = Vector3d::Zero();
    for (int k : gs) sum -= perp(pairs[k].dir);
    if (sum.norm() > 0) up = sum.normalized();
    for (auto& lp : pairs) lp.ground = false;
    for (int k : ground_set(up, &score)) pairs[k].ground = true;
  }
  return up;
}

Geometric label_geometry(const Tree& t, const MatrixX3d& V, const LabelOptions& o) {
  Geometric g;
  g.part.assign(t.n, JointKind::None);
  g.side.assign(t.n, 0);
  if (t.n == 0) return g;

  Vector3d lo = t.P[0], hi = t.P[0];
  for (const auto& p : t.P) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int v = 0; v < V.rows(); ++v) lo = lo.cwiseMin(V.row(v).transpose()), hi = hi.cwiseMax(V.row(v).transpose());
  const double H = std::max((hi - lo).maxCoeff(), 1e-12);
  const double tol = o.mirror_tolerance * H;

  // The main tree: the root with the most joints (IK targets and controls may be extra roots).
  int root = -1;
  size_t best_size = 0;
  for (int j = 0; j < t.n; ++j)
    if (t.parent[j] < 0 && t.subtree(j).size() > best_size) root = j, best_size = t.subtree(j).size();

  // Midline walk: mirror pairs among a midline joint's children are limbs (or, when short, details
  // of the joint they hang from); unpaired children continue the midline.
  std::vector<LimbPair> pairs;
  std::vector<char> in_limb(t.n, 0);
  std::function<void(int)> visit = [&](int j) {
    const auto& ch = t.kids[j];
    std::vector<std::vector<int>> subs;
    for (int c : ch) subs.push_back(t.subtree(c));
    struct Cand { double res; size_t a, b; };
    std::vector<Cand> cands;
    for (size_t a = 0; a < ch.size(); ++a)
      for (size_t b = a + 1; b < ch.size(); ++b) {
        if (subs[a].size() != subs[b].size()) continue;
        const Vector3d ca = t.centroid(subs[a]), cb = t.centroid(subs[b]);
        if ((ca - cb).norm() < tol) continue;  // coincident chains are not left and right
        const Vector3d n = (ca - cb).normalized(), m = 0.5 * (ca + cb);
        if (std::abs((t.P[j] - m).dot(n)) > tol) continue;  // the mirror plane runs through the parent
        const double res = mirror_residual(t, subs[a], subs[b], n, m);
        if (res <= tol) cands.push_back({res, a, b});
      }
    std::sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) { return x.res < y.res; });
    std::vector<char> used(ch.size(), 0);
    for (const Cand& c : cands) {
      if (used[c.a] || used[c.b]) continue;
      used[c.a] = used[c.b] = 1;
      LimbPair lp;
      lp.attach = j;
      lp.a = ch[c.a], lp.b = ch[c.b];
      lp.sa = subs[c.a], lp.sb = subs[c.b];
      double far_a = 0, far_b = 0;
      Vector3d ea = t.P[j], eb = t.P[j];
      for (int k : lp.sa)
        if ((t.P[k] - t.P[j]).norm() > far_a) far_a = (t.P[k] - t.P[j]).norm(), ea = t.P[k];
      for (int k : lp.sb)
        if ((t.P[k] - t.P[j]).norm() > far_b) far_b = (t.P[k] - t.P[j]).norm(), eb = t.P[k];
      lp.dir = 0.5 * (ea + eb) - t.P[j];
      lp.length = 0.5 * (far_a + far_b);
      if (lp.length >= o.min_limb_length * H) {
        pairs.push_back(lp);
        for (int k : lp.sa) in_limb[k] = 1;
        for (int k : lp.sb) in_limb[k] = 1;
      } else {
        // Ears, eyes, stubs: labelled with their parent later; not part of the midline.
        for (int k : lp.sa) in_limb[k] = 2;
        for (int k : lp.sb) in_limb[k] = 2;
      }
    }
    for (size_t c = 0; c < ch.size(); ++c)
      if (!used[c]) visit(ch[c]);
  };
  visit(root);
  if (pairs.empty()) return g;

  // Mirror axis n, every pair's side a on its + side.
  Vector3d n = Vector3d::Zero();
  for (auto& lp : pairs) {
    Vector3d d = t.centroid(lp.sa) - t.centroid(lp.sb);
    if (n.squaredNorm() > 0 && d.dot(n) < 0) std::swap(lp.a, lp.b), std::swap(lp.sa, lp.sb), d = -d;
    n += d;
  }
  n.normalize();
  auto perp = [&](Vector3d v) { return Vector3d(v - v.dot(n) * n); };

  const Vector3d up = ground_up(t, V, o, H, n, pairs);
  if (up.squaredNorm() == 0) return g;

  // Torso: the midline joints from the root to every limb attachment.
  std::vector<char> torso(t.n, 0);
  for (const auto& lp : pairs)
    for (int j = lp.attach; j >= 0 && !torso[j]; j = t.parent[j]) torso[j] = 1;
  torso[root] = 1;
  Vector3d torso_c = Vector3d::Zero();
  int torso_n = 0;
  for (int j = 0; j < t.n; ++j)
    if (torso[j]) torso_c += t.P[j], ++torso_n;
  torso_c /= torso_n;

  // Appendages: midline subtrees off the torso; the highest reaching one (with a bonus for the
  // branching of jaws, ears and eyes) is the head, the ones pointing away from it tails.
  const std::vector<Appendage> apps = appendages(t, torso, in_limb, H);
  int head = -1;
  double head_score = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < apps.size(); ++i) {
    const double sc = (t.P[apps[i].far] - torso_c).dot(up) / H + (apps[i].branches ? 0.15 : 0.0);
    if (sc > head_score) head_score = sc, head = static_cast<int>(i);
  }

  // Forward: perpendicular to up and the mirror axis; its sign from the toes, the head and the tail.
  const Vector3d cue = forward_cue(t, pairs, apps, head, n, up, H);
  const Vector3d f_axis = n.cross(up).normalized();
  Vector3d fwd = cue.dot(f_axis) >= 0 ? f_axis : Vector3d(-f_axis);
  g.forward_evidence = cue.norm() > 0 ? std::abs(cue.dot(f_axis)) / cue.norm() : 0.0;
  if (cue.norm() == 0) g.forward_evidence = 0;
  const Vector3d left = up.cross(fwd);
  g.up = up;
  g.left = left;

  // Sides, limb parts and fore/hind order.
  const int ground_pairs = label_limb_pairs(t, pairs, fwd, left, g);
  for (int j = 0; j < t.n; ++j)
    if (torso[j]) g.part[j] = JointKind::Torso;
  for (size_t i = 0; i < apps.size(); ++i) {
    const Appendage& a = apps[i];
    if (static_cast<int>(i) == head) {
      label_head_chain(t, a, g);
    } else if (head >= 0 && (t.P[a.far] - t.P[a.attach]).dot(t.P[apps[head].far] - t.P[apps[head].attach]) < 0) {
      g.part[a.root] = JointKind::Tail;
    } else {
      g.part[a.root] = JointKind::Torso;
    }
  }
  // Everything else follows its parent (fingers their hand, ears their head).
  for (int j = 0; j < t.n; ++j)
    if (g.part[j] == JointKind::None && t.parent[j] >= 0) {
      g.part[j] = g.part[t.parent[j]];
      g.side[j] = g.side[t.parent[j]];
    }
  // Joints outside the main tree stay None: their names or a fallback decide.
  const auto main_tree = t.subtree(root);
  std::vector<char> in_main(t.n, 0);
  for (int j : main_tree) in_main[j] = 1;
  for (int j = 0; j < t.n; ++j)
    if (!in_main[j]) g.part[j] = JointKind::None, g.side[j] = 0;

  // Class: four legs on the ground, or a biped leaning like a bird.
  guess_class_from_limbs(t, pairs, apps, head, ground_pairs, up, H, o, g);
  g.ok = true;
  return g;
}

// The chains of a labelled limb family: joints whose parent is not in the same chain.
struct Chain { int root; std::vector<int> joints; };
std::vector<Chain> chains_of(const Tree& t, const std::vector<JointKind>& part, const std::vector<char>& side, JointKind p) {
  std::vector<Chain> out;
  for (int j = 0; j < t.n; ++j) {
    if (part[j] != p) continue;
    const int q = t.parent[j];
    if (q >= 0 && part[q] == p && side[q] == side[j]) continue;
    Chain c{j, {}};
    for (int k : t.subtree(j))
      if (part[k] == p && side[k] == side[j]) c.joints.push_back(k);
    out.push_back(c);
  }
  return out;
}

// The skeleton as a tree with rest positions.
Tree joint_tree(const Skeleton& s) {
  Tree t;
  t.n = s.size();
  t.parent.resize(t.n);
  t.kids.resize(t.n);
  const auto G = rest_global_transforms(s);
  for (int j = 0; j < t.n; ++j) {
    t.parent[j] = s.joints[j].parent;
    if (t.parent[j] >= 0) t.kids[t.parent[j]].push_back(j);
    t.P.push_back(G[j].block<3, 1>(0, 3));
  }
  return t;
}

// Where each joint's skin is: the weighted centroid of its vertices (its own position without).
std::vector<Vector3d> skin_centroids(const Tree& t, const MatrixX3d& V, const SkinWeights& W) {
  std::vector<Vector3d> skin_at = t.P;
  if (W.size() == 0) return skin_at;
  std::vector<Vector3d> sum(t.n, Vector3d::Zero());
  std::vector<double> wsum(t.n, 0.0);
  for (int v = 0; v < W.outerSize(); ++v)
    for (SkinWeights::InnerIterator it(W, v); it; ++it)
      sum[it.col()] += it.value() * V.row(v).transpose(), wsum[it.col()] += it.value();
  for (int j = 0; j < t.n; ++j)
    if (wsum[j] > 1e-9) skin_at[j] = sum[j] / wsum[j];
  return skin_at;
}

// Left from the names: per named part, the mean of its L joints minus that of its R joints (not
// pairs by name: the Fox numbers every node, "b_LeftLeg01_015" vs "b_RightLeg01_019"), summed;
// mid: the mean of those pairs' midpoints. Zero when no part has both sides.
void names_left_axis(const Tree& t, const std::vector<JointNameInfo>& names, Vector3d& left, Vector3d& mid) {
  left.setZero();
  mid.setZero();
  int pairs = 0;
  std::map<JointKind, std::pair<Vector3d, int>> sum[2];
  for (int j = 0; j < t.n; ++j) {
    if (!names[j].side || names[j].part == JointKind::None) continue;
    auto& e = sum[names[j].side == 'L' ? 0 : 1][names[j].part];
    if (e.second == 0) e.first.setZero();
    e.first += t.P[j];
    ++e.second;
  }
  for (const auto& [k, l] : sum[0])
    if (auto it = sum[1].find(k); it != sum[1].end()) {
      const Vector3d ml = l.first / l.second, mr = it->second.first / it->second.second;
      left += ml - mr;
      mid += 0.5 * (ml + mr);
      ++pairs;
    }
  if (pairs > 0) mid /= pairs;
}

// Arms that reach down to the feet are front legs: whether the lowest arm joint lies within a
// quarter of the mean leg length of the lowest leg joint, along up (from the legs' feet to their
// roots). H: the skeleton's extent.
bool arms_reach_the_ground(const Tree& t, const std::vector<JointKind>& part, const std::vector<char>& side, double H) {
  const auto legs = chains_of(t, part, side, JointKind::Leg);
  const auto arms = chains_of(t, part, side, JointKind::Arm);
  Vector3d up = Vector3d::Zero();
  for (const auto& ch : legs) {
    int far = ch.root;
    for (int k : ch.joints)
      if ((t.P[k] - t.P[ch.root]).norm() > (t.P[far] - t.P[ch.root]).norm()) far = k;
    up += t.P[ch.root] - t.P[far];
  }
  if (!(up.norm() > 1e-9 * H)) return false;
  const double leg_len = up.norm() / legs.size();
  up.normalize();
  double floor = std::numeric_limits<double>::infinity(), arm_low = floor;
  for (const auto& ch : legs)
    for (int k : ch.joints) floor = std::min(floor, t.P[k].dot(up));
  for (const auto& ch : arms)
    for (int k : ch.joints) arm_low = std::min(arm_low, t.P[k].dot(up));
  return arm_low - floor < 0.25 * leg_len;
}

}  // namespace

std::string label_part(const std::string& label) {
  const auto dot = label.rfind('.');
  if (dot != std::string::npos && (label.substr(dot) == ".L" || label.substr(dot) == ".R")) return label.substr(0, dot);
  return label;
}

char label_side(const std::string& label) {
  if (label.size() >= 2 && label[label.size() - 2] == '.') {
    if (label.back() == 'L') return 'L';
    if (label.back() == 'R') return 'R';
  }
  return 0;
}

CharacterClass class_from_labels(const Skeleton& s) {
  bool fore = false, hind = false, arm = false, leg = false, wing = false;
  for (const auto& j : s.joints) {
    const std::string p = label_part(j.label);
    fore |= p == "foreleg";
    hind |= p == "hindleg";
    arm |= p == "arm";
    leg |= p == "leg";
    wing |= p == "wing";
  }
  if (fore && hind) return CharacterClass::Quadruped;
  if (wing && (leg || hind)) return CharacterClass::Bird;
  if (arm && leg) return CharacterClass::Humanoid;
  return CharacterClass::Unknown;
}

Result<LabelReport> label_joints(Skeleton& s, CharacterClass cls, const MatrixX3d& V, const SkinWeights& W,
                                 const LabelOptions& o) {
  if (s.empty()) return bad_input("", "the skeleton has no joints");
  if (auto e = validate_skeleton(s); !e.empty()) return bad_input("", e);
  if (W.size() > 0 && (W.rows() != V.rows() || W.cols() != s.size()))
    return bad_input("", "skin weights are " + std::to_string(W.rows()) + " by " + std::to_string(W.cols()) +
                             " for " + std::to_string(V.rows()) + " vertices and " + std::to_string(s.size()) + " joints");
  return guard("", [&]() -> LabelReport {
    const Tree t = joint_tree(s);
    Vector3d lo = t.P[0], hi = t.P[0];
    for (const auto& p : t.P) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double H = std::max((hi - lo).maxCoeff(), 1e-12);

    const std::vector<Vector3d> skin_at = skin_centroids(t, V, W);

    std::vector<JointNameInfo> names;
    for (const auto& j : s.joints) names.push_back(parse_joint_name(j.name));
    const Geometric geo = label_geometry(t, V, o);

    Vector3d names_left = Vector3d::Zero(), names_mid = Vector3d::Zero();
    names_left_axis(t, names, names_left, names_mid);
    Vector3d side_axis = Vector3d::Zero(), side_origin = Vector3d::Zero();
    if (names_left.norm() > 1e-9 * H) side_axis = names_left.normalized(), side_origin = names_mid;
    else if (geo.ok) side_axis = geo.left, side_origin = t.P[0];

    // Names first; children of limbs, heads and tails inherit; the geometry fills the rest.
    enum Source { FromName, FromGeometry, Fallback };
    std::vector<JointKind> part(t.n, JointKind::None);
    std::vector<char> side(t.n, 0);
    std::vector<Source> src(t.n, Fallback);
    for (int j = 0; j < t.n; ++j) {
      const int p = t.parent[j];
      const JointNameInfo& ni = names[j];
      if (p >= 0 && (is_limb(part[p]) || part[p] == JointKind::Head || part[p] == JointKind::Tail)) {
        part[j] = part[p], side[j] = side[p], src[j] = src[p];
        continue;
      }
      if (p >= 0 && part[p] == JointKind::Neck) {
        if (ni.part == JointKind::Head || ni.part == JointKind::Neck) part[j] = ni.part, src[j] = FromName;
        else if (geo.part[j] == JointKind::Head || geo.part[j] == JointKind::Neck) part[j] = geo.part[j], src[j] = FromGeometry;
        else part[j] = JointKind::Neck, src[j] = src[p];
        continue;
      }
      if (ni.part != JointKind::None) {
        part[j] = ni.part, side[j] = ni.side, src[j] = FromName;
      } else if (geo.part[j] != JointKind::None) {
        part[j] = geo.part[j], side[j] = geo.side[j], src[j] = FromGeometry;
      } else {
        part[j] = JointKind::Torso, src[j] = Fallback;
      }
      if (!is_limb(part[j])) side[j] = 0;
      if (is_limb(part[j]) && !side[j]) {
        // A limb joint whose name has no side: the side of the midline its skin (or itself) is on.
        double off = side_axis.squaredNorm() > 0 ? (skin_at[j] - side_origin).dot(side_axis) : 0.0;
        if (std::abs(off) > 0.01 * H) side[j] = off > 0 ? 'L' : 'R';
        else if (geo.side[j]) side[j] = geo.side[j];
        else part[j] = JointKind::Torso, src[j] = Fallback;  // a control joint on the midline
      }
    }

    // A neck without a head (CesiumMan's "neck_joint_2" is the head bone): the last joint of each
    // neck chain skins the head, so it and what hangs from it are the head.
    if (std::none_of(part.begin(), part.end(), [](JointKind k) { return k == JointKind::Head; }))
      for (int j = 0; j < t.n; ++j) {
        if (part[j] != JointKind::Neck) continue;
        const bool end = std::none_of(t.kids[j].begin(), t.kids[j].end(), [&](int c) { return part[c] == JointKind::Neck; });
        if (end)
          for (int k : t.subtree(j)) part[k] = JointKind::Head;
      }

    // The class: given, or from what the names and the limbs say.
    bool named_wing = false, named_arm = false, named_leg = false, named_fore_hind = false;
    for (int j = 0; j < t.n; ++j) {
      if (src[j] != FromName) continue;
      named_wing |= part[j] == JointKind::Wing;
      named_arm |= part[j] == JointKind::Arm;
      named_leg |= part[j] == JointKind::Leg;
      named_fore_hind |= part[j] == JointKind::ForeLeg || part[j] == JointKind::HindLeg;
    }
    CharacterClass c = cls;
    if (c == CharacterClass::Unknown) {
      if (named_fore_hind) {
        c = CharacterClass::Quadruped;
      } else if (named_leg && named_arm) {
        c = arms_reach_the_ground(t, part, side, H) ? CharacterClass::Quadruped
            : named_wing                             ? CharacterClass::Bird
                                                     : CharacterClass::Humanoid;
      } else if (named_wing && named_leg) {
        c = CharacterClass::Bird;
      } else if (geo.ok) {
        c = geo.guess;
      }
    }
    bool has_wing = false;
    for (int j = 0; j < t.n; ++j) has_wing |= part[j] == JointKind::Wing;
    for (int j = 0; j < t.n; ++j) {
      JointKind& p = part[j];
      if (c == CharacterClass::Quadruped) {
        if (p == JointKind::Arm) p = JointKind::ForeLeg;
        else if (p == JointKind::Leg) p = JointKind::HindLeg;
      } else if (c == CharacterClass::Bird) {
        if (p == JointKind::Arm && !has_wing) p = JointKind::Wing;
        else if (p == JointKind::ForeLeg || p == JointKind::HindLeg) p = JointKind::Leg;
      } else {
        if (p == JointKind::ForeLeg) p = JointKind::Arm;
        else if (p == JointKind::HindLeg) p = JointKind::Leg;
      }
    }

    LabelReport rep;
    rep.character_class = c;
    // Double-check the named sides against the facing the geometry sees.
    if (names_left.norm() > 1e-9 * H && geo.ok && geo.forward_evidence > 0.5) {
      rep.side_agreement = names_left.normalized().dot(geo.left);
      if (rep.side_agreement < o.flip_sides_below) {
        rep.sides_flipped = true;
        for (int j = 0; j < t.n; ++j)
          if (src[j] == FromName && side[j]) side[j] = side[j] == 'L' ? 'R' : 'L';
      }
    }

    bool any_name = false, any_geo = false;
    for (int j = 0; j < t.n; ++j) {
      std::string label = joint_kind_text(part[j]);
      if (!label.empty() && is_limb(part[j])) label += side[j] == 'L' ? ".L" : ".R";
      s.joints[j].label = label;
      any_name |= src[j] == FromName;
      any_geo |= src[j] == FromGeometry;
      rep.joints.emplace_back(s.joints[j].name, label);
      if (label.empty()) rep.unlabelled.push_back(s.joints[j].name);
      else ++rep.labelled;
    }
    rep.method = any_name && any_geo ? "names+geometry" : any_geo ? "geometry" : "names";
    return rep;
  });
}

}  // namespace chimera
