// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Closest-point queries on a fixed triangle mesh: point-to-mesh distance as a bounding-volume
// hierarchy query (an axis-aligned box tree split at the median face centroid), each candidate
// triangle measured by closest_point_on_triangle (Ericson 2005, 5.1.5).
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

class ClosestPointIndex {
 public:
  struct Hit {
    int face = -1;                                          // -1 only for an empty mesh
    Eigen::Vector3d point = Eigen::Vector3d::Zero();        // closest point on that face
    Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // of `point` in the face, each in [0,1]
    double squared_distance = 0.0;                          // infinity for an empty mesh
  };

  // V is #V by 3, F is #F by 3 with indices in 0..#V-1 (precondition); both are copied, so the
  // index outlives its arguments. Building costs O(#F log #F).
  ClosestPointIndex(const MatrixX3d& V, const MatrixX3i& F);
  // The same answer as measuring every face: the smallest distance and, among faces at exactly
  // that distance, the lowest face index.
  Hit closest(const Eigen::Vector3d& p) const;
  // Unsigned distance from p to the mesh (infinity for an empty mesh).
  double distance(const Eigen::Vector3d& p) const;
  int num_faces() const { return static_cast<int>(F_.rows()); }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children; both -1 for a leaf
    int begin = 0, end = 0;     // leaf faces: order_[begin, end)
  };
  int build(int begin, int end);
  MatrixX3d V_;
  MatrixX3i F_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace chimera
