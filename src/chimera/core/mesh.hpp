// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The triangle mesh: welded topology plus per-corner attributes kept apart from it.
//
// Formats such as glTF split vertices wherever a UV seam or a normal crease runs. Here the split is
// kept only in the attribute tables: V holds each surface point once, F indexes it, and the corner
// tables (FTC, FN) index UVs and normals per triangle corner. So topology queries on (V, F) see the
// closed 2-manifold the artist modelled, while export can split again exactly where it must.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace chimera {

using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX2d = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using MatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX4d = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;

struct Mesh {
  MatrixX3d V;    // #V by 3 positions, one row per surface point
  MatrixX3i F;    // #F by 3 vertex indices, counter-clockwise seen from outside
  MatrixX2d TC;   // #TC by 2 texture coordinates (glTF convention: v down), may be empty
  MatrixX3i FTC;  // #F by 3 indices into TC per corner; empty iff TC is empty
  MatrixX3d N;    // #N by 3 unit normals, may be empty
  MatrixX3i FN;   // #F by 3 indices into N per corner; empty iff N is empty
  MatrixX4d C;    // #V by 4 RGBA vertex colours in [0,1], may be empty
  Eigen::VectorXi FM;  // #F material index per face (into RiggedModel::materials), may be empty

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  bool has_uv() const { return TC.rows() > 0; }
  bool has_normals() const { return N.rows() > 0; }
};

// Checks sizes, index ranges and finiteness; returns an empty string when valid, otherwise a
// one-line description of the first problem found.
std::string validate_mesh(const Mesh& m);

// Appends b to a, offsetting every index table. Attribute tables that only one side has are filled
// with defaults for the other side's corners (UV (0,0), normal from the face).
void append_mesh(Mesh& a, const Mesh& b);

}  // namespace chimera
