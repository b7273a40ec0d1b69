// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/segment_parts.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <map>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "chimera/core/skin.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/rig/bone_segments.hpp"

namespace chimera {

namespace {

using Tri = std::array<int, 3>;

// The mesh as growable tables while cuts refine it.
struct Work {
  std::vector<Eigen::Vector3d> V;
  std::vector<Tri> F;
  std::vector<Eigen::Vector2d> TC;
  std::vector<Tri> FTC;
  std::vector<Eigen::Vector3d> N;
  std::vector<Tri> FN;
  std::vector<Eigen::Vector4d> C;
  std::vector<int> FM;
  std::vector<std::vector<Influence>> W;  // sorted by joint
  std::vector<int> face_part;
  bool has_tc = false, has_n = false, has_c = false, has_fm = false;
};

Work to_work(const RiggedModel& m) {
  Work w;
  const Mesh& me = m.mesh;
  const int nv = me.num_vertices(), nf = me.num_faces();
  w.V.resize(nv);
  for (int v = 0; v < nv; ++v) w.V[v] = me.V.row(v).transpose();
  w.F.resize(nf);
  for (int f = 0; f < nf; ++f) w.F[f] = {me.F(f, 0), me.F(f, 1), me.F(f, 2)};
  w.has_tc = me.TC.rows() > 0 && me.FTC.rows() == nf;
  if (w.has_tc) {
    w.TC.resize(me.TC.rows());
    for (int i = 0; i < me.TC.rows(); ++i) w.TC[i] = me.TC.row(i).transpose();
    w.FTC.resize(nf);
    for (int f = 0; f < nf; ++f) w.FTC[f] = {me.FTC(f, 0), me.FTC(f, 1), me.FTC(f, 2)};
  }
  w.has_n = me.N.rows() > 0 && me.FN.rows() == nf;
  if (w.has_n) {
    w.N.resize(me.N.rows());
    for (int i = 0; i < me.N.rows(); ++i) w.N[i] = me.N.row(i).transpose();
    w.FN.resize(nf);
    for (int f = 0; f < nf; ++f) w.FN[f] = {me.FN(f, 0), me.FN(f, 1), me.FN(f, 2)};
  }
  w.has_c = me.C.rows() == nv && nv > 0;
  if (w.has_c) {
    w.C.resize(nv);
    for (int v = 0; v < nv; ++v) w.C[v] = me.C.row(v).transpose();
  }
  w.has_fm = me.FM.size() == nf && nf > 0;
  if (w.has_fm) w.FM.assign(me.FM.data(), me.FM.data() + nf);
  w.W.resize(nv);
  for (int v = 0; v < nv && v < m.weights.rows(); ++v)
    for (SkinWeights::InnerIterator it(m.weights, v); it; ++it)
      if (it.value() != 0.0) w.W[v].push_back({static_cast<int>(it.col()), it.value()});
  for (auto& row : w.W)
    std::sort(row.begin(), row.end(), [](const Influence& a, const Influence& b) { return a.joint < b.joint; });
  w.face_part.assign(nf, 0);
  return w;
}

void from_work(const Work& w, int num_joints, RiggedModel& m) {
  Mesh& me = m.mesh;
  const int nv = static_cast<int>(w.V.size()), nf = static_cast<int>(w.F.size());
  me.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v) me.V.row(v) = w.V[v].transpose();
  me.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) me.F.row(f) << w.F[f][0], w.F[f][1], w.F[f][2];
  if (w.has_tc) {
    me.TC.resize(static_cast<int>(w.TC.size()), 2);
    for (size_t i = 0; i < w.TC.size(); ++i) me.TC.row(i) = w.TC[i].transpose();
    me.FTC.resize(nf, 3);
    for (int f = 0; f < nf; ++f) me.FTC.row(f) << w.FTC[f][0], w.FTC[f][1], w.FTC[f][2];
  }
  if (w.has_n) {
    me.N.resize(static_cast<int>(w.N.size()), 3);
    for (size_t i = 0; i < w.N.size(); ++i) me.N.row(i) = w.N[i].transpose();
    me.FN.resize(nf, 3);
    for (int f = 0; f < nf; ++f) me.FN.row(f) << w.FN[f][0], w.FN[f][1], w.FN[f][2];
  }
  if (w.has_c) {
    me.C.resize(nv, 4);
    for (int v = 0; v < nv; ++v) me.C.row(v) = w.C[v].transpose();
  }
  if (w.has_fm) me.FM = Eigen::Map<const Eigen::VectorXi>(w.FM.data(), nf);
  m.weights = make_weights(nv, num_joints, w.W);
}

std::vector<Influence> lerp_weights(const std::vector<Influence>& a, const std::vector<Influence>& b, double t) {
  std::vector<Influence> out;
  size_t i = 0, k = 0;
  while (i < a.size() || k < b.size()) {
    if (k == b.size() || (i < a.size() && a[i].joint < b[k].joint)) {
      out.push_back({a[i].joint, (1 - t) * a[i].weight});
      ++i;
    } else if (i == a.size() || b[k].joint < a[i].joint) {
      out.push_back({b[k].joint, t * b[k].weight});
      ++k;
    } else {
      out.push_back({a[i].joint, (1 - t) * a[i].weight + t * b[k].weight});
      ++i;
      ++k;
    }
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const Influence& x) { return x.weight <= 0.0; }), out.end());
  return out;
}

// Vertex neighbourhoods, which part owns each vertex alone, and vertex areas.
struct Adjacency {
  std::vector<std::vector<int>> nbr;
  std::vector<int> vertex_part;  // the part of all incident faces; -1 on a loop, -2 if unreferenced
  std::vector<double> area;      // a third of the incident faces' area
};

Adjacency adjacency(const Work& w) {
  const int nv = static_cast<int>(w.V.size());
  Adjacency a;
  a.nbr.assign(nv, {});
  a.vertex_part.assign(nv, -2);
  a.area.assign(nv, 0.0);
  for (size_t f = 0; f < w.F.size(); ++f) {
    const Tri& t = w.F[f];
    const double ar = 0.5 * (w.V[t[1]] - w.V[t[0]]).cross(w.V[t[2]] - w.V[t[0]]).norm();
    for (int i = 0; i < 3; ++i) {
      const int v = t[i];
      a.nbr[v].push_back(t[(i + 1) % 3]);
      a.nbr[v].push_back(t[(i + 2) % 3]);
      a.area[v] += ar / 3.0;
      int& vp = a.vertex_part[v];
      if (vp == -2) vp = w.face_part[f];
      else if (vp != w.face_part[f]) vp = -1;
    }
  }
  for (auto& n : a.nbr) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return a;
}

struct CrossEdge {
  int in = -1, out = -1;  // endpoint inside the child's region, and outside
};

// A candidate cut: the level set g = 0 bounding the child's region inside part P.
struct Candidate {
  std::string name;
  bool valid = false;
  std::string why;
  std::vector<double> g;
  std::vector<char> inside;       // vertex in the child's region
  std::vector<CrossEdge> loop;    // crossing edges in loop order, child on the left
  double cost = 0.0;              // skin weight on the wrong side, area-weighted
};

// f: the child subtree's weight per vertex; foreign: the largest weight of another child subtree
// of P still to be cut, which the child's region may not exceed `level` of.
void evaluate(const Work& w, const Adjacency& adj, int P, const std::vector<double>& f,
              const std::vector<double>& foreign, double level, Candidate& cand) {
  const int nv = static_cast<int>(w.V.size());
  const std::vector<double>& g = cand.g;
  auto mask = [&](int v) { return adj.vertex_part[v] == P; };
  // The component of {g > 0} in P's interior where the child's weight peaks.
  int seed = -1;
  for (int v = 0; v < nv; ++v)
    if (mask(v) && g[v] > 0 && (seed < 0 || f[v] > f[seed])) seed = v;
  if (seed < 0) {
    cand.why = "no vertex on the child's side";
    return;
  }
  std::vector<char> main(nv, 0);
  std::deque<int> queue{seed};
  main[seed] = 1;
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (int u : adj.nbr[v])
      if (!main[u] && mask(u) && g[u] > 0) {
        main[u] = 1;
        queue.push_back(u);
      }
  }
  // Of what remains, the piece carrying most of the other joints' weight is the parent's side;
  // the rest (holes in the child's region) joins the child, so that one loop is left.
  std::vector<int> comp(nv, -1);
  std::vector<double> comp_mass;
  for (int s = 0; s < nv; ++s) {
    if (main[s] || comp[s] >= 0) continue;
    const int id = static_cast<int>(comp_mass.size());
    double mass = 0.0;
    comp[s] = id;
    queue.assign(1, s);
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      mass += adj.area[v] * (1.0 - f[v]);
      for (int u : adj.nbr[v])
        if (!main[u] && comp[u] < 0) {
          comp[u] = id;
          queue.push_back(u);
        }
    }
    comp_mass.push_back(mass);
  }
  if (comp_mass.empty()) {
    cand.why = "the child's side covers the whole part";
    return;
  }
  const int outside = static_cast<int>(std::max_element(comp_mass.begin(), comp_mass.end()) - comp_mass.begin());
  cand.inside.assign(nv, 0);
  for (int v = 0; v < nv; ++v) cand.inside[v] = comp[v] != outside;
  const std::vector<char>& in = cand.inside;

  // The child's region may not take vertices that another part's weights dominate.
  for (int v = 0; v < nv; ++v)
    if (in[v] && foreign[v] > level) {
      cand.why = "the region reaches into another part's weights";
      return;
    }
  // Every boundary edge must be a true crossing of g inside P; otherwise the region runs into
  // another part's loop and the cut would not be a clean level set.
  std::unordered_map<std::uint64_t, int> cross_id;
  std::vector<CrossEdge> cross;
  for (int v = 0; v < nv; ++v) {
    if (!in[v]) continue;
    for (int u : adj.nbr[v]) {
      if (in[u]) continue;
      // u may lie on another part's loop: the new loop then runs beside it, sharing no vertex.
      if (!mask(v) || !(g[v] > 0) || g[u] > 0) {
        cand.why = "the region touches another part";
        return;
      }
      cross_id.emplace(edge_key(v, u), static_cast<int>(cross.size()));
      cross.push_back({v, u});
    }
  }
  if (cross.empty()) {
    cand.why = "no boundary";
    return;
  }
  // The loop: in each face the level set crosses, one step from one crossing edge to the other.
  std::vector<int> next(cross.size(), -1), prev_count(cross.size(), 0);
  for (size_t fi = 0; fi < w.F.size(); ++fi) {
    const Tri& t = w.F[fi];
    const int n_in = in[t[0]] + in[t[1]] + in[t[2]];
    if (n_in > 0 && w.face_part[fi] != P) {
      cand.why = "the region encloses another part";
      return;
    }
    if (n_in == 0 || n_in == 3) continue;
    int k = 0;  // the lone corner, on its own side
    for (int kk = 0; kk < 3; ++kk)
      if (in[t[kk]] != in[t[(kk + 1) % 3]] && in[t[kk]] != in[t[(kk + 2) % 3]]) k = kk;
    const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
    const int eab = cross_id.at(edge_key(a, b)), eac = cross_id.at(edge_key(a, c));
    const int from = in[a] ? eab : eac, to = in[a] ? eac : eab;
    if (next[from] >= 0) {
      cand.why = "non-manifold crossing";
      return;
    }
    next[from] = to;
    ++prev_count[to];
  }
  for (size_t e = 0; e < cross.size(); ++e)
    if (next[e] < 0 || prev_count[e] != 1) {
      cand.why = "open crossing";
      return;
    }
  std::vector<char> seen(cross.size(), 0);
  int e = 0;
  while (!seen[e]) {
    seen[e] = 1;
    cand.loop.push_back(cross[e]);
    e = next[e];
  }
  if (cand.loop.size() != cross.size()) {
    cand.why = "the cut has several loops";
    cand.loop.clear();
    return;
  }
  if (cand.loop.size() < 3) {
    cand.why = "degenerate loop";
    cand.loop.clear();
    return;
  }
  double cost = 0.0;
  for (int v = 0; v < nv; ++v)
    if (mask(v)) cost += adj.area[v] * (in[v] ? 1.0 - f[v] : f[v]);
  cand.cost = cost;
  cand.valid = true;
}

// Splits the crossing edges of the chosen cut and the faces they border; the child's side goes
// to part `child`. Returns the loop (new vertices, child on the left).
std::vector<int> apply_cut(Work& w, const Candidate& cand, int child, int P, double min_t) {
  struct Split {
    int vertex;
    int lo;
    double t_lo;  // parameter from the lower-index end
  };
  std::unordered_map<std::uint64_t, Split> splits;
  std::vector<int> loop;
  for (const CrossEdge& e : cand.loop) {
    const double ga = cand.g[e.in], gb = cand.g[e.out];
    double t = ga / (ga - gb);
    t = std::clamp(t, min_t, 1.0 - min_t);
    const int v = static_cast<int>(w.V.size());
    w.V.push_back((1 - t) * w.V[e.in] + t * w.V[e.out]);
    w.W.push_back(lerp_weights(w.W[e.in], w.W[e.out], t));
    if (w.has_c) w.C.push_back((1 - t) * w.C[e.in] + t * w.C[e.out]);
    const int lo = std::min(e.in, e.out);
    splits.emplace(edge_key(e.in, e.out), Split{v, lo, lo == e.in ? t : 1 - t});
    loop.push_back(v);
  }
  // Corner attributes on each side of a seam get their own interpolated entry, shared by the two
  // faces of the edge when they share the end entries.
  std::map<std::tuple<std::uint64_t, int, int>, int> tc_cache, n_cache;
  auto corner = [&](std::map<std::tuple<std::uint64_t, int, int>, int>& cache, auto& table, int a, int b, int ia,
                    int ib, bool normalize) {
    const Split& s = splits.at(edge_key(a, b));
    const int ilo = a == s.lo ? ia : ib, ihi = a == s.lo ? ib : ia;
    auto key = std::make_tuple(edge_key(a, b), ilo, ihi);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    auto value = ((1 - s.t_lo) * table[ilo] + s.t_lo * table[ihi]).eval();
    if (normalize && value.norm() > 0) value.normalize();
    const int id = static_cast<int>(table.size());
    table.push_back(value);
    cache.emplace(key, id);
    return id;
  };
  const int nf = static_cast<int>(w.F.size());
  for (int fi = 0; fi < nf; ++fi) {
    const Tri t = w.F[fi];
    const int n_in = cand.inside[t[0]] + cand.inside[t[1]] + cand.inside[t[2]];
    if (n_in == 0) continue;
    if (n_in == 3) {
      w.face_part[fi] = child;
      continue;
    }
    int k = 0;
    for (int kk = 0; kk < 3; ++kk)
      if (cand.inside[t[kk]] != cand.inside[t[(kk + 1) % 3]] && cand.inside[t[kk]] != cand.inside[t[(kk + 2) % 3]])
        k = kk;
    const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
    const int p = splits.at(edge_key(a, b)).vertex, q = splits.at(edge_key(a, c)).vertex;
    const int lone_part = cand.inside[a] ? child : P, other_part = cand.inside[a] ? P : child;
    // The quad p b c q is split along its shorter diagonal.
    const bool diag_pc = (w.V[p] - w.V[c]).squaredNorm() <= (w.V[b] - w.V[q]).squaredNorm();
    std::array<Tri, 3> tris;
    tris[0] = {a, p, q};
    if (diag_pc) {
      tris[1] = {p, b, c};
      tris[2] = {p, c, q};
    } else {
      tris[1] = {p, b, q};
      tris[2] = {b, c, q};
    }
    auto corners = [&](std::vector<Tri>& ftab, auto& table, auto& cache, bool normalize) {
      const Tri ct = ftab[fi];
      const int ia = ct[k], ib = ct[(k + 1) % 3], ic = ct[(k + 2) % 3];
      const int ip = corner(cache, table, a, b, ia, ib, normalize);
      const int iq = corner(cache, table, a, c, ia, ic, normalize);
      std::array<Tri, 3> out;
      out[0] = {ia, ip, iq};
      if (diag_pc) {
        out[1] = {ip, ib, ic};
        out[2] = {ip, ic, iq};
      } else {
        out[1] = {ip, ib, iq};
        out[2] = {ib, ic, iq};
      }
      ftab[fi] = out[0];
      ftab.push_back(out[1]);
      ftab.push_back(out[2]);
    };
    if (w.has_tc) corners(w.FTC, w.TC, tc_cache, false);
    if (w.has_n) corners(w.FN, w.N, n_cache, true);
    w.F[fi] = tris[0];
    w.face_part[fi] = lone_part;
    for (int i = 1; i < 3; ++i) {
      w.F.push_back(tris[i]);
      w.face_part.push_back(other_part);
      if (w.has_fm) w.FM.push_back(w.FM[fi]);
    }
  }
  return loop;
}

struct PartInfo {
  std::string label;
  int critical = -1;
  int parent = -1;  // parent part
  std::vector<int> joints;
  std::vector<char> subtree;  // joints at or below the critical joint
  bool absorbed = false;
  std::string cut;
  std::vector<std::vector<int>> loops;
};

// Parts from the labels: a joint whose label differs from its parent's starts a part (an
// unlabelled joint takes its parent's label, a root's is "torso"); each part's subtree marks its
// first joint and every joint below it. part_of: #J, the part of each joint.
std::vector<PartInfo> parts_from_labels(const Skeleton& s, std::vector<int>& part_of) {
  const auto& joints = s.joints;
  const int nj = s.size();
  std::vector<std::string> label(nj);
  part_of.assign(nj, -1);
  std::vector<PartInfo> parts;
  for (int j = 0; j < nj; ++j) {
    const int p = joints[j].parent;
    label[j] = !joints[j].label.empty() ? joints[j].label : (p >= 0 ? label[p] : std::string("torso"));
    const bool joins_parent = p >= 0 ? label[p] == label[j] : (!parts.empty() && parts[0].label == label[j]);
    if (joins_parent) {
      part_of[j] = p >= 0 ? part_of[p] : 0;
    } else {
      PartInfo info;
      info.label = label[j];
      info.critical = j;
      info.parent = p >= 0 ? part_of[p] : (parts.empty() ? -1 : 0);
      part_of[j] = static_cast<int>(parts.size());
      parts.push_back(std::move(info));
    }
    parts[part_of[j]].joints.push_back(j);
  }
  for (auto& pi : parts) {
    pi.subtree.assign(nj, 0);
    pi.subtree[pi.critical] = 1;
    for (int j = pi.critical + 1; j < nj; ++j)
      if (joints[j].parent >= 0 && pi.subtree[joints[j].parent]) pi.subtree[j] = 1;
  }
  return parts;
}

}  // namespace

std::string SegmentReport::summary() const {
  std::ostringstream os;
  os << parts.size() << " parts, " << cut_vertices_added << " cut vertices, " << faces_added << " faces added\n";
  for (const auto& p : parts) {
    os << "  " << p.label << ": " << p.faces << " faces, loops [";
    for (size_t i = 0; i < p.loop_sizes.size(); ++i) os << (i ? " " : "") << p.loop_sizes[i];
    os << "], area " << p.area << ", volume " << p.volume;
    if (!p.cut.empty()) os << ", " << p.cut;
    os << "\n";
  }
  for (const auto& a : absorbed) os << "  absorbed " << a << "\n";
  return os.str();
}

double part_area(const Mesh& mesh, const Part& part) {
  double a = 0.0;
  for (int f : part.faces) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)), p2 = mesh.V.row(mesh.F(f, 2));
    a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return a;
}

double part_volume(const Mesh& mesh, const Part& part) {
  std::unordered_set<std::uint64_t> half_edges;
  double vol = 0.0;
  for (int f : part.faces) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)), p2 = mesh.V.row(mesh.F(f, 2));
    vol += p0.dot(p1.cross(p2)) / 6.0;
    for (int i = 0; i < 3; ++i) half_edges.insert(half_edge_key(mesh.F(f, i), mesh.F(f, (i + 1) % 3)));
  }
  std::unordered_map<int, int> loop_of;
  std::vector<Eigen::Vector3d> centroid;
  for (const auto& loop : part.boundary_loops) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int v : loop) {
      c += mesh.V.row(v).transpose();
      loop_of.emplace(v, static_cast<int>(centroid.size()));
    }
    centroid.push_back(loop.empty() ? c : Eigen::Vector3d(c / static_cast<double>(loop.size())));
  }
  // Boundary edges not on a listed loop are capped from the centroid of all such edges' ends.
  std::vector<std::pair<int, int>> open;
  for (int f : part.faces)
    for (int i = 0; i < 3; ++i) {
      const int a = mesh.F(f, i), b = mesh.F(f, (i + 1) % 3);
      if (half_edges.count(half_edge_key(b, a))) continue;
      auto it = loop_of.find(a);
      if (it == loop_of.end()) {
        open.emplace_back(a, b);
        continue;
      }
      const Eigen::Vector3d pa = mesh.V.row(a), pb = mesh.V.row(b);
      vol += centroid[it->second].dot(pb.cross(pa)) / 6.0;
    }
  if (!open.empty()) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto [a, b] : open) c += mesh.V.row(a).transpose();
    c /= static_cast<double>(open.size());
    for (auto [a, b] : open) {
      const Eigen::Vector3d pa = mesh.V.row(a), pb = mesh.V.row(b);
      vol += c.dot(pb.cross(pa)) / 6.0;
    }
  }
  return vol;
}

Result<SegmentReport> segment_parts(RiggedModel& m, const SegmentOptions& opts) {
  const std::string file = m.meta.source_file;
  if (!m.rigged()) return bad_input(file, "segmentation needs a skeleton");
  const int nj = m.skeleton.size();
  if (m.weights.rows() != m.mesh.num_vertices() || m.weights.cols() != nj)
    return bad_input(file, "segmentation needs skin weights for every vertex and joint");
  if (std::string why = validate_mesh(m.mesh); !why.empty()) return bad_input(file, why);
  if (m.mesh.num_faces() == 0) return bad_input(file, "segmentation needs faces");
  const TopologyReport topo = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  if (!topo.closed() || !topo.manifold() || !topo.oriented())
    return bad_input(file, "segmentation needs a closed, manifold, oriented mesh (run make_watertight first)");
  if (std::string why = validate_skeleton(m.skeleton); !why.empty()) return bad_input(file, why);
  return guard(file, [&]() -> SegmentReport {

    const auto& joints = m.skeleton.joints;
    std::vector<int> part_of;
    std::vector<PartInfo> parts = parts_from_labels(m.skeleton, part_of);
    const MatrixX3d P = bind_joint_positions(m.skeleton);

    Work w = to_work(m);
    const int nv0 = static_cast<int>(w.V.size()), nf0 = static_cast<int>(w.F.size());
    SegmentReport report;
    auto effective = [&](int p) {
      while (parts[p].absorbed) p = parts[p].parent;
      return p;
    };
    for (size_t ci = 1; ci < parts.size(); ++ci) {
      PartInfo& part = parts[ci];
      const int parent = effective(part.parent);
      const Adjacency adj = adjacency(w);
      const int nv = static_cast<int>(w.V.size());
      std::vector<double> f(nv, 0.0);
      for (int v = 0; v < nv; ++v) {
        for (const Influence& inf : w.W[v])
          if (part.subtree[inf.joint]) f[v] += inf.weight;
        f[v] = std::clamp(f[v], 0.0, 1.0);
      }
      std::vector<double> foreign(nv, 0.0);
      for (size_t si = ci + 1; si < parts.size(); ++si) {
        if (effective(parts[si].parent) != parent) continue;
        for (int v = 0; v < nv; ++v) {
          double fs = 0.0;
          for (const Influence& inf : w.W[v])
            if (parts[si].subtree[inf.joint]) fs += inf.weight;
          foreign[v] = std::max(foreign[v], fs);
        }
      }
      double child_mass = 0.0;
      for (int v = 0; v < nv; ++v)
        if (adj.vertex_part[v] == parent) child_mass += adj.area[v] * f[v];

      std::vector<Candidate> isolines, planes;
      for (double lv = opts.level; lv <= opts.max_level + 1e-9; lv += std::max(opts.level_step, 1e-3)) {
        Candidate c;
        std::ostringstream name;
        name << "isoline " << lv;
        c.name = name.str();
        c.g.resize(nv);
        for (int v = 0; v < nv; ++v) c.g[v] = f[v] - lv;
        evaluate(w, adj, parent, f, foreign, opts.level, c);
        const bool valid = c.valid;
        isolines.push_back(std::move(c));
        if (valid) break;  // the lowest clean level: closest to the joint
      }
      if (opts.try_planes) {
        const int cj = part.critical, pj = joints[cj].parent;
        int first_child = -1;
        for (int j = cj + 1; j < nj && first_child < 0; ++j)
          if (joints[j].parent == cj && part_of[j] == static_cast<int>(ci)) first_child = j;
        const Eigen::Vector3d x = P.row(cj).transpose();
        Eigen::Vector3d d0 = Eigen::Vector3d::Zero(), d1 = Eigen::Vector3d::Zero();
        if (pj >= 0) d0 = x - P.row(pj).transpose();
        if (first_child >= 0) d1 = P.row(first_child).transpose() - x;
        const double eps = 1e-12 * (1.0 + x.norm());
        if (d1.norm() <= eps) d1 = d0;
        if (d1.norm() > eps) {
          std::vector<Eigen::Vector3d> normals{d1.normalized()};
          if (d0.norm() > eps) {
            const Eigen::Vector3d mean = d0.normalized() + d1.normalized();
            if (mean.norm() > 1e-6 && mean.normalized().dot(normals[0]) < 1 - 1e-9) normals.push_back(mean.normalized());
          }
          for (size_t ni = 0; ni < normals.size(); ++ni)
            for (double s : opts.plane_offsets) {
              Candidate c;
              std::ostringstream name;
              name << "plane " << (ni == 0 ? "bone" : "mean") << " +" << s;
              c.name = name.str();
              const Eigen::Vector3d x0 = x + s * d1;
              c.g.resize(nv);
              for (int v = 0; v < nv; ++v) c.g[v] = normals[ni].dot(w.V[v] - x0);
              evaluate(w, adj, parent, f, foreign, opts.level, c);
              planes.push_back(std::move(c));
            }
        }
      }
      const Candidate* iso = nullptr;
      for (const auto& c : isolines)
        if (c.valid) iso = &c;
      const Candidate* chosen = iso;
      const double limit = (iso ? iso->cost : 0.0) + opts.plane_tolerance * child_mass;
      for (const auto& c : planes)
        if (c.valid && c.cost <= limit && (chosen == iso || c.cost < chosen->cost)) chosen = &c;
      if (!chosen) {
        std::string why = isolines.empty() ? "no level" : isolines.front().why;
        part.absorbed = true;
        for (int j : part.joints) parts[parent].joints.push_back(j);
        report.absorbed.push_back(part.label + ": " + why);
        continue;
      }
      part.cut = chosen->name;
      std::vector<int> loop = apply_cut(w, *chosen, static_cast<int>(ci), parent, opts.min_split_fraction);
      part.loops.push_back(loop);
      std::reverse(loop.begin(), loop.end());
      parts[parent].loops.push_back(std::move(loop));
    }

    // Renumber the surviving parts in creation order.
    std::vector<int> out_index(parts.size(), -1);
    m.meta.parts.clear();
    for (size_t i = 0; i < parts.size(); ++i) {
      if (parts[i].absorbed) continue;
      out_index[i] = static_cast<int>(m.meta.parts.size());
      Part p;
      p.label = parts[i].label;
      p.joints = parts[i].joints;
      std::sort(p.joints.begin(), p.joints.end());
      p.boundary_loops = parts[i].loops;
      m.meta.parts.push_back(std::move(p));
    }
    for (size_t fi = 0; fi < w.F.size(); ++fi) m.meta.parts[out_index[w.face_part[fi]]].faces.push_back(static_cast<int>(fi));
    from_work(w, nj, m);
    report.cut_vertices_added = static_cast<int>(w.V.size()) - nv0;
    report.faces_added = static_cast<int>(w.F.size()) - nf0;
    for (size_t i = 0; i < parts.size(); ++i) {
      if (parts[i].absorbed) continue;
      const Part& p = m.meta.parts[out_index[i]];
      SegmentPartReport r;
      r.label = p.label;
      r.critical_joint = parts[i].critical;
      r.faces = static_cast<int>(p.faces.size());
      for (const auto& l : p.boundary_loops) r.loop_sizes.push_back(static_cast<int>(l.size()));
      r.area = part_area(m.mesh, p);
      r.volume = part_volume(m.mesh, p);
      r.cut = parts[i].cut;
      report.parts.push_back(std::move(r));
    }
    return report;
  });
}

}  // namespace chimera
