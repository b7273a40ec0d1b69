// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/make_watertight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "chimera/core/face_subsets.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/winding_number.hpp"
#include "chimera/ingest/bridge_shells.hpp"
#include "chimera/ingest/transfer_weights.hpp"

namespace chimera {

namespace {

std::string plural(int n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Reverses every face (and its corner tables) so that the surface's normals flip.
void flip_faces(Mesh& m) {
  m.F.col(1).swap(m.F.col(2));
  if (m.FTC.rows()) m.FTC.col(1).swap(m.FTC.col(2));
  if (m.FN.rows()) m.FN.col(1).swap(m.FN.col(2));
}

// src restricted to the listed faces, with its corner tables; vertices stay indexed as before.
Mesh select_mesh(const Mesh& src, const std::vector<int>& faces) {
  Mesh m;
  m.V = src.V;
  m.C = src.C;
  m.F = select_faces(src.F, faces);
  if (src.has_uv()) {
    m.TC = src.TC;
    m.FTC = select_faces(src.FTC, faces);
  }
  if (src.has_normals()) {
    m.N = src.N;
    m.FN = select_faces(src.FN, faces);
  }
  if (src.FM.size()) {
    m.FM.resize(faces.size());
    for (size_t i = 0; i < faces.size(); ++i) m.FM[i] = src.FM[faces[i]];
  }
  return m;
}

// One component of (V, F) as a compact solid.
Solid extract_solid(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  FaceSubset c = compact_faces(V, F, faces);
  return {std::move(c.V), std::move(c.F)};
}

// Area and signed volume of the faces listed.
double area_of(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  return surface_area(V, select_faces(F, faces));
}

double volume_of(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  return signed_volume(V, select_faces(F, faces));
}

// Edge length of equilateral triangles that tile `area` with about `faces` of them.
double edge_for_face_count(double area, int faces) {
  return std::sqrt(4.0 * area / (std::sqrt(3.0) * std::max(faces, 1)));
}

struct Candidate {
  MatrixX3d V;
  MatrixX3i F;
};

// Drops shells that lie inside the others' volume without touching them: the union of a solid
// with one inside it is the outer solid. Returns how many were dropped.
int drop_enclosed_shells(MatrixX3d& V, MatrixX3i& F) {
  auto shells = component_faces(F, static_cast<int>(V.rows()));
  if (shells.size() < 2) return 0;
  std::vector<int> keep;
  int dropped = 0;
  for (size_t c = 0; c < shells.size(); ++c) {
    std::vector<int> others;
    for (size_t d = 0; d < shells.size(); ++d)
      if (d != c) others.insert(others.end(), shells[d].begin(), shells[d].end());
    const int f = shells[c][0];
    const Eigen::Vector3d p = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
    if (winding_number(V, select_faces(F, others), p) > 0.5) {
      ++dropped;
      continue;
    }
    keep.insert(keep.end(), shells[c].begin(), shells[c].end());
  }
  if (dropped) {
    std::sort(keep.begin(), keep.end());
    Solid s = extract_solid(V, F, keep);
    V = std::move(s.V);
    F = std::move(s.F);
  }
  return dropped;
}

// Exact results rounded to doubles can put two vertices on one point, leaving degenerate faces;
// merging such vertices removes them.
void weld_rounded(MatrixX3d& V, MatrixX3i& F) {
  Mesh m;
  m.V = std::move(V);
  m.F = std::move(F);
  weld_vertices(m, 0.0);
  V = std::move(m.V);
  F = std::move(m.F);
}

// Every closed part of the filled surface (V2, F2) turned outward on its own, for the union
// treats each as a solid; flat slivers (two faces back to back, left by splitting non-manifold
// edges) smaller than min_component_area_fraction dropped. `parts` gets each part's faces.
// False, with the reason, for a part that encloses no volume; an error when nothing does.
bool orient_parts_outward(MatrixX3d& V2, MatrixX3i& F2, double diag, double total_area, const WatertightOptions& opts,
                          WatertightReport& rep, std::vector<std::vector<int>>& parts, std::string& why) {
  parts = component_faces(F2, static_cast<int>(V2.rows()));
  const double tiny_volume = 1e-9 * diag * diag * diag;
  if (std::abs(signed_volume(V2, F2)) <= tiny_volume && std::all_of(parts.begin(), parts.end(), [&](const auto& p) {
        return std::abs(volume_of(V2, F2, p)) <= tiny_volume;
      }))
    throw InputError("the surface encloses no volume (it is flat or a single open sheet)");
  int flipped = 0, slivers = 0;
  std::vector<int> kept;
  for (size_t c = 0; c < parts.size(); ++c) {
    const double vol = volume_of(V2, F2, parts[c]);
    if (std::abs(vol) <= tiny_volume) {
      if (area_of(V2, F2, parts[c]) < opts.min_component_area_fraction * total_area) {
        ++slivers;
        continue;
      }
      why = "a part with " + plural(static_cast<int>(parts[c].size()), "face", "faces") + " encloses no volume";
      return false;
    }
    if (vol < 0) {
      for (int f : parts[c]) std::swap(F2(f, 1), F2(f, 2));
      ++flipped;
    }
    kept.insert(kept.end(), parts[c].begin(), parts[c].end());
  }
  if (slivers) {
    rep.components_removed += slivers;
    rep.steps.push_back("removed " + plural(slivers, "flat sliver", "flat slivers"));
    std::sort(kept.begin(), kept.end());
    Solid s = extract_solid(V2, F2, kept);
    V2 = std::move(s.V);
    F2 = std::move(s.F);
    parts = component_faces(F2, static_cast<int>(V2.rows()));
  }
  if (flipped) {
    rep.orientation_fixed = true;
    rep.steps.push_back("reversed " + plural(flipped, "inside-out part", "inside-out parts"));
  }
  return true;
}

// Fill holes, orient, unite. Returns false with the reason when the light repair cannot give a
// valid solid, so that the caller wraps instead.
bool repair_by_filling(const MatrixX3d& V, const MatrixX3i& F, const WatertightOptions& opts, double diag,
                       double total_area, WatertightReport& rep, Candidate& out, std::string& why) {
  MatrixX3d V2;
  MatrixX3i F2;
  const HoleFilling hf = fill_holes(V, F, opts.fair_holes, V2, F2);
  rep.holes_filled = hf.holes_filled;
  rep.holes_unfilled = hf.holes_unfilled;
  if (hf.split_vertices > 0)
    rep.steps.push_back("split " + plural(hf.split_vertices, "non-manifold vertex", "non-manifold vertices"));
  if (hf.holes_filled > 0)
    rep.steps.push_back("filled " + plural(hf.holes_filled, "hole", "holes") +
                        (opts.fair_holes ? " (refined, faired)" : " (refined)"));
  if (hf.holes_unfilled > 0) {
    why = plural(hf.holes_unfilled, "hole", "holes") + " could not be filled";
    return false;
  }
  const TopologyReport t = analyze_topology(F2, static_cast<int>(V2.rows()));
  if (!t.closed() || !t.manifold() || !t.oriented()) {
    why = "filling left " + std::to_string(t.boundary_edges) + " border, " + std::to_string(t.nonmanifold_edges) +
          " non-manifold edges and " + std::to_string(t.nonmanifold_vertices) + " non-manifold vertices";
    return false;
  }

  std::vector<std::vector<int>> parts;
  if (!orient_parts_outward(V2, F2, diag, total_area, opts, rep, parts, why)) return false;

  // Pairs inside one part make it unusable as a boolean operand; pairs across parts are what
  // the union resolves.
  Eigen::VectorXi comp(F2.rows());  // face -> part, as orient_parts_outward numbered them
  for (size_t c = 0; c < parts.size(); ++c)
    for (int f : parts[c]) comp[f] = static_cast<int>(c);
  int self_intersecting = 0;
  {
    std::vector<char> bad(parts.size(), 0);
    for (const auto& [a, b] : self_intersecting_faces(V2, F2))
      if (comp[a] == comp[b]) bad[comp[a]] = 1;
    for (char b : bad) self_intersecting += b;
  }

  if (parts.size() == 1 && self_intersecting == 0) {
    out.V = std::move(V2);
    out.F = std::move(F2);
    return true;
  }
  if (self_intersecting)
    rep.steps.push_back(self_intersecting == 1 ? std::string("1 part intersects itself")
                                               : std::to_string(self_intersecting) + " parts intersect themselves");
  double largest_volume = 0, largest_area = 0;
  for (const auto& part : parts) {
    largest_volume = std::max(largest_volume, volume_of(V2, F2, part));
    largest_area = std::max(largest_area, area_of(V2, F2, part));
  }
  std::vector<size_t> order(parts.size());  // largest first: the union grows from the body
  {
    std::vector<double> volume(parts.size());
    for (size_t c = 0; c < parts.size(); ++c) volume[c] = volume_of(V2, F2, parts[c]);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return volume[a] > volume[b]; });
  }

  // Exact placements that modellers and mirroring produce (three triangles through one point,
  // intersection points that round onto one double) defeat CGAL or leave degenerate faces; a
  // jitter far below the model's precision breaks such ties, so later attempts use one.
  std::vector<std::string> failures;
  for (int attempt = 0; attempt <= 2; ++attempt) {
    const double amount = 1e-6 * attempt * diag;
    MatrixX3d J = V2;
    if (attempt > 0) {
      std::mt19937 rng(attempt);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      for (int i = 0; i < J.rows(); ++i)
        for (int k = 0; k < 3; ++k) J(i, k) += amount * u(rng);
    }
    std::string how, fail;
    bool united = false;
    if (self_intersecting == 0) {
      std::vector<Solid> solids;
      for (size_t c : order) solids.push_back(extract_solid(J, F2, parts[c]));
      united = union_of_solids(solids, out.V, out.F, &fail);
      how = "corefinement";
    }
    if (!united) {
      // Parts that intersect themselves, or a union that failed: autorefine everything at once.
      std::string fail2;
      united = self_union(J, F2, out.V, out.F, &fail2);
      fail = fail.empty() ? fail2 : fail + "; " + fail2;
      how = "autorefinement (self-union)";
    }
    if (united) {
      weld_rounded(out.V, out.F);
      // The union contains every part, so it cannot be much smaller than the largest; CGAL's
      // experimental self-union sometimes discards the wrong side of a tangle instead of failing.
      if (signed_volume(out.V, out.F) < 0.7 * largest_volume || surface_area(out.V, out.F) < 0.5 * largest_area) {
        fail = "the union by " + how + " lost most of the largest part";
        united = false;
      }
    }
    std::vector<std::string> notes;
    if (united) {
      const int nested = drop_enclosed_shells(out.V, out.F);
      if (nested) notes.push_back("dropped " + plural(nested, "enclosed shell", "enclosed shells"));
      int bridges = 0;
      auto bridged = bridge_shells(out.V, out.F, opts.max_bridge_gap_fraction * diag, opts.bridge_radius_fraction * diag);
      united = bridged.ok();
      if (!united) {
        fail = bridged.error().message;
      } else if (bridged->bridges > 0) {
        out.V = std::move(bridged->V);
        out.F = std::move(bridged->F);
        bridges = bridged->bridges;
        notes.push_back(bridged->note);
      }
      if (united) weld_rounded(out.V, out.F);
      if (united && !is_watertight_solid(out.V, out.F, &fail)) {
        fail = "after the union by " + how + ": " + fail;
        united = false;
      }
      rep.bridges = bridges;
    }
    if (!united) {
      failures.push_back(fail);
      continue;
    }
    if (attempt > 0) {
      char buf[120];
      std::snprintf(buf, sizeof buf, "jittered vertices by %.2g to break degenerate intersections", amount);
      rep.steps.push_back(buf);
    }
    rep.steps.push_back("united " + plural(static_cast<int>(parts.size()), "part", "parts") + " by " + how);
    for (auto& n : notes) rep.steps.push_back(std::move(n));
    rep.union_used = true;
    rep.union_operands = static_cast<int>(parts.size());
    return true;
  }
  why = failures.front();
  if (failures.back() != failures.front()) why += " (with jitter: " + failures.back() + ")";
  return false;
}

// Alpha wrap of the soup, grown until it is one shell, then remeshed isotropically.
bool repair_by_wrapping(const MatrixX3d& V, const MatrixX3i& F, const WatertightOptions& opts, double diag,
                        int target_faces, WatertightReport& rep, Candidate& out, std::string& why) {
  double alpha = diag / opts.wrap_alpha_ratio;
  const double offset = diag / opts.wrap_offset_ratio;
  MatrixX3d W;
  MatrixX3i WF;
  for (int attempt = 0;; ++attempt) {
    alpha_wrap(V, F, alpha, offset, W, WF);
    if (WF.rows() == 0) {
      why = "alpha wrapping produced no surface";
      return false;
    }
    auto shells = component_faces(WF, static_cast<int>(W.rows()));
    if (shells.size() == 1 || attempt >= opts.wrap_retries) {
      if (shells.size() > 1) {
        // Keep the largest shell; say how much was lost.
        std::vector<double> area(shells.size());
        for (size_t c = 0; c < shells.size(); ++c) area[c] = area_of(W, WF, shells[c]);
        const size_t best = std::max_element(area.begin(), area.end()) - area.begin();
        const double total = std::accumulate(area.begin(), area.end(), 0.0);
        Solid s = extract_solid(W, WF, shells[best]);
        W = std::move(s.V);
        WF = std::move(s.F);
        rep.components_removed += static_cast<int>(shells.size() - 1);
        char buf[160];
        std::snprintf(buf, sizeof buf, "dropped %d separate wrapped shells (%.2f%% of the wrapped area)",
                      static_cast<int>(shells.size() - 1), 100.0 * (1.0 - area[best] / total));
        rep.steps.push_back(buf);
      }
      break;
    }
    alpha *= opts.wrap_alpha_growth;
  }
  // A ball as large as alpha also spans narrow gaps that the character has on purpose (between a
  // leg and a tail, an arm and the body), which turns them into handles; parts cannot be cut off
  // along one loop around a handle. Smaller balls are tried while the wrap stays one shell.
  for (int attempt = 0; attempt < opts.wrap_genus_retries; ++attempt) {
    const int genus = analyze_topology(WF, static_cast<int>(W.rows())).genus;
    if (genus <= 0) break;
    MatrixX3d W2;
    MatrixX3i WF2;
    alpha_wrap(V, F, alpha / opts.wrap_alpha_growth, offset, W2, WF2);
    if (WF2.rows() == 0 || component_faces(WF2, static_cast<int>(W2.rows())).size() != 1) break;
    if (analyze_topology(WF2, static_cast<int>(W2.rows())).genus >= genus) break;
    alpha /= opts.wrap_alpha_growth;
    W = std::move(W2);
    WF = std::move(WF2);
    rep.steps.push_back("wrapped again with a smaller ball to open a handle the wrap had bridged");
  }
  rep.wrap_used = true;
  rep.wrap_alpha = alpha;
  rep.wrap_offset = offset;
  {
    char buf[160];
    std::snprintf(buf, sizeof buf, "alpha-wrapped as a solid (alpha %.4g, offset %.4g): %d faces", alpha, offset,
                  static_cast<int>(WF.rows()));
    rep.steps.push_back(buf);
  }
  if (signed_volume(W, WF) < 0) {
    for (int f = 0; f < WF.rows(); ++f) std::swap(WF(f, 1), WF(f, 2));
  }
  // A wrapped sheet is a slab 2 offsets thick (volume / half its area); a solid is far thicker.
  if (std::abs(signed_volume(W, WF)) < 4.0 * offset * 0.5 * surface_area(W, WF))
    throw InputError("the surface encloses no volume (it is flat or a single open sheet)");
  if (target_faces > 0) {
    MatrixX3d R = W;
    MatrixX3i RF = WF;
    remesh_isotropic(R, RF, edge_for_face_count(surface_area(W, WF), target_faces), opts.remesh_iterations);
    std::string remesh_why;
    if (is_watertight_solid(R, RF, &remesh_why)) {
      W = std::move(R);
      WF = std::move(RF);
      rep.remeshed = true;
      rep.steps.push_back("remeshed isotropically to " + std::to_string(WF.rows()) + " faces");
    } else {
      rep.steps.push_back("kept the wrap unremeshed (remeshing gave: " + remesh_why + ")");
    }
  }
  if (!is_watertight_solid(W, WF, &why)) {
    why = "the wrap is not a valid solid: " + why;
    return false;
  }
  out.V = std::move(W);
  out.F = std::move(WF);
  return true;
}

// A closed piece's self-intersections mended locally (kept is that piece, outward): each cluster
// cut out and refilled on its own, else CGAL's local repair, slower and coarser. Returns false
// when neither gives a watertight solid of the input's genus (the reason in `why`).
bool mend_self_intersections(const Mesh& kept, const WatertightOptions& opts,
                             const std::vector<std::pair<int, int>>& pairs_before, const TopologyReport& before,
                             WatertightReport& rep, Candidate& result, std::string& why) {
  bool ok = false;
  // Cut out and refill each cluster on its own (flipping kept the face order, so the
  // pairs still apply); CGAL's local repair is the fallback, slower and coarser.
  result.V = kept.V;
  result.F = kept.F;
  RefillReport refilled;
  ok = refill_self_intersections(result.V, result.F, opts.refill, &refilled, &pairs_before) &&
       analyze_topology(result.F, static_cast<int>(result.V.rows())).genus == before.genus &&
       is_watertight_solid(result.V, result.F, &why);
  if (ok) {
    int rings = 0;
    for (const auto& c : refilled.clusters) rings = std::max(rings, c.rings);
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "removed %d self-intersecting face pairs in %d clusters by cutting out and refilling "
                  "their surroundings (at most %d rings): %d faces out, %d in, %.1f%% of the vertices kept",
                  rep.self_intersections_before, static_cast<int>(refilled.clusters.size()), rings,
                  refilled.faces_removed, refilled.faces_added,
                  100.0 * refilled.vertices_kept / std::max(1, before.vertices));
    rep.steps.push_back(buf);
  } else {
    rep.steps.push_back("could not refill the self-intersecting regions (" +
                        plural(refilled.pairs_left, "pair", "pairs") + " left)");
    result.V = kept.V;
    result.F = kept.F;
    ok = remove_self_intersections_locally(result.V, result.F) && is_watertight_solid(result.V, result.F, &why);
    if (ok)
      rep.steps.push_back("removed " + plural(rep.self_intersections_before, "self-intersecting face pair",
                                              "self-intersecting face pairs") +
                          " by local remeshing");
    else
      rep.steps.push_back("could not remove the self-intersections locally");
  }
  return ok;
}

// Carries UVs, normals, colours, materials and (when kept_weights is given) the skin weights from
// the kept input onto the repaired surface `mesh` by closest point, blending the weights where
// the repair joined pieces skinned apart; the steps and distances go into rep.
SkinWeights carry_attributes(const Mesh& kept, const SkinWeights* kept_weights, const WatertightOptions& opts, Mesh& mesh,
                             WatertightReport& rep) {
  const ClosestPointIndex index(kept.V, kept.F);
  transfer_surface_attributes(kept, index, mesh);
  rep.uv_transferred = kept.has_uv();
  if (kept.has_uv())
    rep.steps.push_back(rep.wrap_used ? "re-derived UVs on the new surface by closest point"
                                      : "carried UVs over by closest point (unchanged on kept faces)");
  for (int v = 0; v < mesh.V.rows(); ++v)
    rep.max_weight_transfer_distance =
        std::max(rep.max_weight_transfer_distance, std::sqrt(index.closest(mesh.V.row(v).transpose()).squared_distance));
  SkinWeights weights;
  if (kept_weights) {
    weights = transfer_weights(index, kept.F, *kept_weights, kept.V, mesh.V);
    char buf[160];
    std::snprintf(buf, sizeof buf, "carried skin weights over by closest point (farthest %.3g)",
                  rep.max_weight_transfer_distance);
    rep.steps.push_back(buf);
    BlendedWeights blended = blend_junction_weights(index, kept.V, kept.F, mesh.V, mesh.F, weights, opts.junction_blend);
    rep.weight_junction_edges = blended.junction_edges;
    rep.weight_blended_vertices = blended.blended_vertices;
    if (blended.blended_vertices > 0) {
      weights = std::move(blended.weights);
      std::snprintf(buf, sizeof buf, "blended the weights of %d vertices around %d edges joining pieces skinned apart",
                    blended.blended_vertices, blended.junction_edges);
      rep.steps.push_back(buf);
    }
    if (auto e = validate_weights(weights, 1e-9); !e.empty())
      throw std::runtime_error("weight transfer failed: " + e);
  }
  return weights;
}

}  // namespace

bool is_watertight_solid(const MatrixX3d& V, const MatrixX3i& F, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (F.rows() == 0) return fail("no faces");
  const TopologyReport t = analyze_topology(F, static_cast<int>(V.rows()));
  if (t.boundary_edges) return fail(plural(t.boundary_edges, "border edge", "border edges"));
  if (t.nonmanifold_edges) return fail(plural(t.nonmanifold_edges, "non-manifold edge", "non-manifold edges"));
  if (t.nonmanifold_vertices)
    return fail(plural(t.nonmanifold_vertices, "non-manifold vertex", "non-manifold vertices"));
  if (t.inconsistent_edges) return fail(plural(t.inconsistent_edges, "inconsistently oriented edge", "inconsistently oriented edges"));
  if (t.components != 1) return fail(std::to_string(t.components) + " components");
  if (!(signed_volume(V, F) > 0)) return fail("non-positive volume (inside out or flat)");
  if (!self_intersecting_faces(V, F, 1).empty()) return fail("self-intersecting faces");
  return true;
}

std::string WatertightReport::summary() const {
  std::ostringstream s;
  if (already_watertight && self_intersections_after > 0) {
    s << "closed, kept as modelled with " << plural(self_intersections_after, "self-intersecting face pair", "self-intersecting face pairs");
    if (orientation_fixed) s << ", faces reversed";
  } else if (already_watertight) {
    s << (orientation_fixed ? "watertight after reversing its faces" : "already watertight");
  } else {
    std::vector<std::string> what;
    if (self_intersections_removed)
      what.push_back("mended " + plural(self_intersections_removed, "self-intersection", "self-intersections"));
    if (components_removed) what.push_back("removed " + plural(components_removed, "component", "components"));
    if (holes_filled && !wrap_used) what.push_back("filled " + plural(holes_filled, "hole", "holes"));
    if (union_used) what.push_back("united " + std::to_string(union_operands) + " parts");
    if (bridges) what.push_back("bridged " + plural(bridges, "gap", "gaps"));
    if (wrap_used) what.push_back(remeshed ? "alpha-wrapped and remeshed" : "alpha-wrapped");
    if (what.empty() && orientation_fixed) what.push_back("reoriented");
    for (size_t i = 0; i < what.size(); ++i) s << (i ? ", " : "") << what[i];
  }
  char buf[200];
  std::snprintf(buf, sizeof buf, ": %d -> %d faces, 1 component, genus %d, %.2f s", faces_before, faces_after,
                genus_after, seconds);
  s << buf;
  return s.str();
}

Result<WatertightReport> make_watertight(RiggedModel& m, const WatertightOptions& opts) {
  return guard(m.meta.source_file, [&]() -> WatertightReport {
    const auto t0 = std::chrono::steady_clock::now();
    if (auto e = validate_mesh(m.mesh); !e.empty()) throw InputError(e);
    if (m.rigged() && (m.weights.rows() != m.mesh.V.rows() || m.weights.cols() != m.skeleton.size()))
      throw InputError("skin weights do not match the mesh and skeleton");
    WatertightReport rep;
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

    // Work on a copy, so that m is untouched on failure. Welding is load_model's job; doing it
    // again is a no-op then, and rescues callers that built the model themselves.
    RiggedModel w;
    w.mesh = m.mesh;
    w.skeleton = m.skeleton;
    w.weights = m.weights;
    const int unwelded = w.mesh.num_vertices();
    weld_model(w);
    if (w.mesh.num_vertices() != unwelded)
      rep.steps.push_back("welded " + plural(unwelded - w.mesh.num_vertices(), "duplicate vertex", "duplicate vertices"));
    const Mesh& src = w.mesh;
    if (src.F.rows() == 0) throw InputError("no triangles left after welding");

    const TopologyReport before = analyze_topology(src.F, src.num_vertices());
    rep.vertices_before = before.vertices;
    rep.faces_before = before.faces;
    rep.components_before = before.components;
    rep.boundary_edges_before = before.boundary_edges;
    rep.nonmanifold_edges_before = before.nonmanifold_edges;
    rep.nonmanifold_vertices_before = before.nonmanifold_vertices;
    rep.inconsistent_edges_before = before.inconsistent_edges;
    const auto pairs_before = self_intersecting_faces(src.V, src.F);
    rep.self_intersections_before = static_cast<int>(pairs_before.size());
    rep.volume_before = signed_volume(src.V, src.F);

    const double total_area = surface_area(src.V, src.F);
    const double diag = bounding_box(src.V).diagonal();
    if (!(total_area > 0) || !(diag > 0)) throw InputError("the surface has no area");

    auto commit = [&](Mesh mesh, SkinWeights weights) {
      m.mesh = std::move(mesh);
      if (m.rigged()) m.weights = std::move(weights);
      if (!m.meta.parts.empty()) {
        m.meta.parts.clear();  // face lists of the old surface
        rep.steps.push_back("cleared the part segmentation of the old surface");
      }
      const TopologyReport after = analyze_topology(m.mesh.F, m.mesh.num_vertices());
      rep.vertices_after = after.vertices;
      rep.faces_after = after.faces;
      rep.genus_after = after.genus;
      rep.volume_after = signed_volume(m.mesh.V, m.mesh.F);
      rep.seconds = seconds();
    };

    const bool closed_one = before.closed() && before.manifold() && before.oriented() && before.components == 1;
    const double tiny_volume = 1e-9 * diag * diag * diag;
    if (closed_one && !(std::abs(rep.volume_before) > tiny_volume))
      throw InputError("the closed surface encloses no volume");
    // Passing a closed input through, reversed if it is inside out.
    auto pass_through = [&](const std::string& note) {
      rep.already_watertight = true;
      Mesh mesh = src;
      if (rep.volume_before < 0) {
        flip_faces(mesh);
        rep.orientation_fixed = true;
        rep.steps.push_back("reversed all faces (the surface was inside out)");
      }
      rep.steps.push_back(note);
      rep.self_intersections_after = rep.self_intersections_before;
      commit(std::move(mesh), w.weights);
      return rep;
    };
    if (closed_one && rep.self_intersections_before == 0)
      return pass_through("already one closed, oriented 2-manifold without self-intersections");

    Candidate result;
    std::string why;
    bool ok = false;
    Mesh kept;
    if (closed_one) {
      // One closed piece that intersects itself: mend the intersections locally when they are
      // few, else keep it as modelled (wrapping would cost its detail) unless told otherwise.
      kept = src;
      if (rep.volume_before < 0) flip_faces(kept);
      if (rep.self_intersections_before <= opts.max_local_repair_pairs) {
        ok = mend_self_intersections(kept, opts, pairs_before, before, rep, result, why);
        if (ok) rep.self_intersections_removed = rep.self_intersections_before;
      }
      if (!ok && opts.keep_closed_self_intersecting)
        return pass_through("kept " +
                            plural(rep.self_intersections_before, "self-intersecting face pair",
                                   "self-intersecting face pairs") +
                            " of the closed input as modelled");
    }

    if (!ok) {
      // Drop specks; keep at least the largest component.
      auto comps = component_faces(src.F, src.num_vertices());
      std::vector<double> comp_area(comps.size());
      for (size_t c = 0; c < comps.size(); ++c) comp_area[c] = area_of(src.V, src.F, comps[c]);
      const size_t largest = std::max_element(comp_area.begin(), comp_area.end()) - comp_area.begin();
      std::vector<int> kept_faces;
      double removed_area = 0;
      for (size_t c = 0; c < comps.size(); ++c) {
        if (c != largest && comp_area[c] < opts.min_component_area_fraction * total_area) {
          ++rep.components_removed;
          removed_area += comp_area[c];
          continue;
        }
        kept_faces.insert(kept_faces.end(), comps[c].begin(), comps[c].end());
      }
      std::sort(kept_faces.begin(), kept_faces.end());
      rep.area_removed_fraction = removed_area / total_area;
      if (rep.components_removed) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "removed %d tiny %s (%.3f%% of the area)", rep.components_removed,
                      rep.components_removed == 1 ? "component" : "components", 100.0 * rep.area_removed_fraction);
        rep.steps.push_back(buf);
      }
      kept = select_mesh(src, kept_faces);

      if (!opts.force_wrap) {
        ok = repair_by_filling(kept.V, kept.F, opts, diag, total_area, rep, result, why);
        if (!ok) {
          rep.fallback_reason = why;
          rep.steps.push_back("abandoned filling and union: " + why);
        }
      } else {
        rep.fallback_reason = "wrapping was forced";
      }
      if (!ok) {
        const int target = opts.remesh_target_faces < 0    ? 0
                           : opts.remesh_target_faces == 0 ? std::max(5000, rep.faces_before)
                                                           : opts.remesh_target_faces;
        if (!repair_by_wrapping(kept.V, kept.F, opts, diag, target, rep, result, why))
          throw std::runtime_error("could not make the surface watertight: " + why);
      }
    }

    // Carry everything over from the kept part of the input.
    Mesh mesh;
    mesh.V = std::move(result.V);
    mesh.F = std::move(result.F);
    SkinWeights weights = carry_attributes(kept, m.rigged() ? &w.weights : nullptr, opts, mesh, rep);
    if (auto e = validate_mesh(mesh); !e.empty()) throw std::runtime_error("repaired mesh is invalid: " + e);
    commit(std::move(mesh), std::move(weights));
    return rep;
  });
}

}  // namespace chimera
