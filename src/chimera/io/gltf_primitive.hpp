// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A glTF mesh primitive's vertex data (a block: positions, normals, UVs, colours and skin
// influences, shared by the primitives that share their attribute accessors) and its triangles,
// decoded and checked; errors thrown as InputError (one line), converted by read_gltf.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

struct Block {
  int skin = -1;  // tinygltf skin index, or -1 for a rigid mesh node
  int node = -1;
  MatrixX3d V, N;
  MatrixX2d TC;
  MatrixX4d C;
  bool has_n = false, has_tc = false, has_c = false;
  std::vector<std::vector<Influence>> infl;  // joints index the block's skin.joints
};

struct Piece {
  int block = -1;
  MatrixX3i F;
  int material = -1;
};

// The primitive's attributes into b (its skin and node set by the caller). skin_joints: the
// number of joints of the skin the mesh node uses (0 for a rigid node); JOINTS_n must index it,
// and each vertex's weights sum to 1 within 1e-2 (then renormalized).
void decode_block(const tinygltf::Model& g, const tinygltf::Primitive& p, const std::string& who, int skin_joints, Block& b);
// The primitive's triangles (TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN), indices checked
// against num_vertices.
MatrixX3i decode_faces(const tinygltf::Model& g, const tinygltf::Primitive& p, const std::string& who, int num_vertices);
bool is_triangle_mode(int mode);
// Positions by M, normals by its inverse transpose (renormalized).
void transform_block(Block& b, const Eigen::Matrix4d& M);

}  // namespace chimera::io
