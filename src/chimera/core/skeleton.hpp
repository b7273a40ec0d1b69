// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A joint tree with names, semantic labels, rest transforms and inverse bind matrices.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/transform.hpp"

namespace chimera {

struct Joint {
  std::string name;
  int parent = -1;           // index into Skeleton::joints, -1 for a root; always < own index
  std::string label;         // semantic label ("torso", "arm.L", ...); empty until labelled
  Trs rest;                  // local transform relative to the parent in the rest pose
  Eigen::Matrix4d inverse_bind = Eigen::Matrix4d::Identity();  // model space -> joint space at bind
  // Provenance, kept through merges so that animate can replay a part's own motion: the model
  // (Metadata::name) and joint name this joint came from. Empty: the model's own joint.
  std::string source_model;
  std::string source_joint;
};

struct Skeleton {
  std::vector<Joint> joints;  // parents precede children

  int size() const { return static_cast<int>(joints.size()); }
  bool empty() const { return joints.empty(); }
  int find(const std::string& name) const;  // -1 if absent
  std::vector<int> children(int j) const;
  std::vector<int> roots() const;
};

// Model-space transforms of every joint from local ones (#J of them), composed along the tree.
std::vector<Eigen::Matrix4d> global_transforms(const Skeleton& s, const std::vector<Trs>& local);
std::vector<Eigen::Matrix4d> rest_global_transforms(const Skeleton& s);
std::vector<Trs> rest_pose(const Skeleton& s);
// Sets every inverse bind matrix to the inverse of the joint's rest global transform.
void rebind_to_rest(Skeleton& s);
// Returns an empty string when parents are ordered, names unique and transforms finite.
std::string validate_skeleton(const Skeleton& s);
// Reorders joints so that parents precede children; returns old index -> new index.
std::vector<int> sort_topologically(Skeleton& s);

}  // namespace chimera
