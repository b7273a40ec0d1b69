// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The rigid pieces of an articulated print: the closed surface cut at every kept joint (5.3).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"
#include "chimera/core/trace.hpp"

namespace chimera {

// One cut: piece `child` is split off piece `parent` (parent < child; piece 0 is the root) by the
// plane through `point` with normal `normal` pointing into the child.
struct PieceCut {
  int child = 1;
  int parent = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  double gap = 0.4;      // the child starts this far beyond the plane: the slot the joint moves in
  double reach = 10.0;   // the child's cross-section is measured this far beyond the plane
};

struct CutPiecesOptions {
  double lateral_margin = 0.15;   // the cutter box is this fraction wider than the child's section
  double min_lateral = 1.0;       // ... and at least this much (model units)
  double sliver_volume = 0.5;     // components smaller than this are dropped (model units cubed)
  Trace trace;                    // one line per cut (core/trace.hpp); empty: none
};

// Cuts the closed surface (V, F: #V by 3, #F by 3) into cuts.size() + 1 closed pieces. Each vertex
// belongs to a piece (vertex_piece, #V): the one of its dominant bone group. A cut removes from its
// parent piece the part inside a box that starts at the plane and spans the child's vertices near
// it, and keeps as the child the part beyond the gap. Components are owned by the majority of
// their vertices' nearest input vertex; one on the wrong side (the box caught a bit of the
// parent, or the child leaves the box) is left out, its volume added to *dropped_volume. Booleans
// are exact (solid_boolean). A cut that leaves either side empty (two joints closer than their
// pieces) fails with *failed_cut set to its index.
Result<std::vector<Mesh>> cut_pieces(const Mesh& surface, const std::vector<int>& vertex_piece,
                                     const std::vector<PieceCut>& cuts, const CutPiecesOptions& o = {},
                                     double* dropped_volume = nullptr, int* failed_cut = nullptr);

// The components of a mesh as separate meshes (unused vertices dropped).
std::vector<Mesh> split_components(const Mesh& m);

}  // namespace chimera
