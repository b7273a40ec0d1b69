// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Optimal boundary bridge triangulation (BBT) between two closed boundary loops, paper section 4.1
// after Fuchs, Kedem & Uselton 1977 / Christiansen & Sederberg.
//
// A BBT of loops P (m vertices) and Q (n vertices) is a closed strip of m + n triangles, each made
// by a P-succeed step (triangle p_i p_i+1 q_j) or a Q-succeed step (triangle p_i q_j q_j+1). Every
// such strip is a monotone path from (0, s) to (m, s + n) in the (i, j) grid for some starting
// correspondence s, and its cost is the sum of E_m over its triangles.
//
// Orientation. Both loops are given the way boundary_loops returns them: each runs with its own
// mesh on the left. Two loops that face each other across a gap then run in opposite directions
// in space, so Q is walked backwards: the strip pairs p_0, p_1, ... with q_s, q_s-1, ... and every
// bridge triangle traverses each loop edge against its mesh face, so the merged surface is
// consistently oriented.
//
// Search. The cost of every step is tabulated once (2mn triangles). One dynamic programme over the
// grid DAG (equivalent to the paper's Dijkstra, as the graph is acyclic) solves a fixed start; the
// best start is found exactly with Maes' divide and conquer for cyclic alignment (1990): optimal
// paths for different starts can be chosen not to cross, so the path for a middle start is searched
// only between the paths of its neighbours. O(mn log n) in all.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

// One side of the bridge: a closed loop and the mesh normals around it.
struct BridgeLoop {
  MatrixX3d points;          // #k by 3 loop positions, the mesh on the left of p_i -> p_i+1
  MatrixX3d edge_normals;    // #k by 3 unit normal of the mesh face on edge (p_i, p_i+1)
  MatrixX3d vertex_normals;  // #k by 3 unit area-weighted normal of the mesh faces around p_i
  std::vector<int> edge_faces;  // #k mesh face on edge (p_i, p_i+1); empty if not built from a mesh
  int size() const { return static_cast<int>(points.rows()); }
};

// The loop V(loop[0]), V(loop[1]), ... of mesh (V, F), which must run with the mesh on its left:
// each half-edge loop[i] -> loop[i+1] must belong to a face. Errors name the first edge that
// does not.
Result<BridgeLoop> make_bridge_loop(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& loop);

struct BridgeOptions {
  double shape_weight = 0.2;  // w in E_m = w E_s + E_r (paper Eq. 1)
};

struct Bridge {
  // m + n triangles; P vertex i is index i, Q vertex j is index m + j. Oriented consistently with
  // both meshes (see above).
  std::vector<std::array<int, 3>> triangles;
  double cost = 0.0;  // sum of E_m over the triangles
  int start = 0;      // the Q vertex that p_0 is first bridged to
};

// The optimal BBT. Errors: a loop with fewer than 3 vertices, mismatched or non-finite arrays.
Result<Bridge> bridge_triangulation(const BridgeLoop& P, const BridgeLoop& Q, const BridgeOptions& opts = {});

// Baseline: zips the loops greedily from p_0 and its nearest q, always taking the shorter of the
// two candidate diagonals. Same conventions and errors as bridge_triangulation; cost uses E_m too.
Result<Bridge> naive_zip_bridge(const BridgeLoop& P, const BridgeLoop& Q, const BridgeOptions& opts = {});

// E_m of one bridge triangle in Bridge's index convention (two consecutive vertices of one loop in
// strip order and one of the other). NaN if tri is not such a triangle.
double bridge_triangle_cost(const BridgeLoop& P, const BridgeLoop& Q, const std::array<int, 3>& tri,
                            const BridgeOptions& opts = {});

// Estimated normal of the unknown bridge triangle across bridge edge (p_i, q_j). The neighbour
// contains that edge, so its normal is perpendicular to it: we take the mean of the two
// endpoints' mesh normals and rotate it about the loops' tangent into the plane perpendicular to
// the edge (removing its component along the edge). Where that vanishes (the mesh normals point
// along the edge, as on a flat cut) we use the normal of the ruled strip, edge x tangent, which
// points outward of the bridge for the orientation above.
Eigen::Vector3d bridge_edge_normal(const BridgeLoop& P, const BridgeLoop& Q, int i, int j);

// paper §4.1 Eq. 1: E_m = w E_s + E_r.
inline double merge_energy(double shape, double regularity, double w) { return w * shape + regularity; }
// paper §4.1 Eq. 2: E_s = 3 - n_t.n_1 - n_t.n_2 - n_t.n_3 (n_t zero for a degenerate triangle: E_s = 3).
double normal_consistency(const Eigen::Vector3d& nt, const Eigen::Vector3d& n1, const Eigen::Vector3d& n2,
                          const Eigen::Vector3d& n3);
// paper §4.1 Eq. 3: E_r = |2 sqrt(3) r / l - 1|, r the inradius and l the longest edge; 0 for an
// equilateral triangle, 1 for a degenerate one.
double triangle_regularity(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace chimera
