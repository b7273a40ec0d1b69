// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The rotation that brings an unrigged character mesh to the canonical frame (+Y up, +Z forward,
// +X the character's left), from its geometry alone: "principal axes plus symmetry".
//
// 1. Left/right axis: the normal of the reflection plane (detect_symmetry). Up and forward then
//    lie in that plane, which leaves one angle and one sign to find.
// 2. Up: every direction u of the plane, in steps of `sweep_step_deg`, is scored as a ground. The
//    contacts are the vertices within `contact_band` of the lowest extent along -u; a standing
//    character rests on its feet, so the centroid of the solid must project inside the 2-D hull
//    of the contacts, and the deeper inside the more stable the pose (the signed distance, the
//    "margin"). A lying character is stable too, so the margin is multiplied by the extent along
//    u (characters stand on their longest or nearly longest axis; heuristic). With u in the
//    symmetry plane the contacts are mirror-symmetric by construction, so feet come in pairs.
//    The best direction is refined to the ground plane of its contacts (a line fit of height
//    against the fore-aft coordinate of the contact vertices, iterated), so that a model whose
//    soles are tilted (the elephant, ~30 deg) gets the soles' normal rather than the sweep's best
//    stability; the refinement is kept only when it stays close to the swept direction.
// 3. Forward sign: one curve skeleton is computed for the first candidate frame and mirrored for
//    the other (a half turn about Y), and guess_class embeds the three templates in both (report
//    off, no retries). The rig tells the head and tail of quadrupeds and birds apart, but a
//    biped's templates fit both ways nearly equally, so a geometric cue is added: toes point
//    forward (per side, the sole's centroid lies ahead of the ankle's cross-section). The frame
//    with the lower best-class score minus toe_weight times the cue wins; it also gives the class.
//
// Everything is deterministic (seeded sampling, a fixed sweep, deterministic skeletons). The
// confidence is the product of three heuristics in [0, 1]: how distinct the best ground is from the
// best one more than 30 degrees away, how much cheaper the chosen forward sign is, and how
// symmetric the shape is; a sphere has no distinct ground and gets a low confidence.
#include <Eigen/Core>
#include <string>

#include "chimera/core/mesh.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/core/trace.hpp"
#include "chimera/ingest/detect_symmetry.hpp"
#include "chimera/rig/curve_skeleton.hpp"

namespace chimera {

struct GeometryFrameOptions {
  SymmetryOptions symmetry;
  CurveSkeletonOptions skeleton;
  double sweep_step_deg = 1.0;  // candidate ups in the symmetry plane
  // Contacts: vertices within this fraction of the shape's size (twice its largest distance from
  // the centroid) above the lowest point along the candidate up; 2% spans a sole tilted by one
  // sweep step over a body length and is still well below the height of an ankle.
  double contact_band = 0.02;
  int refine_iterations = 4;     // of the ground-plane fit
  double max_refine_deg = 20.0;  // a ground-plane fit turning the up further than this is dropped
  double distinct_deg = 30.0;    // the runner-up ground for the confidence is at least this far away
  // Weight of the toe cue (sole centroid ahead of the ankle, in units of the size) against the
  // rig's score: a human's toes reach ~0.1 size ahead of the ankle, worth a clear rig decision.
  double toe_weight = 10.0;
  // Forward sign cost gap (guess_class score units) at which the sign confidence reaches 1 - 1/e.
  double sign_scale = 1.0;
  Trace trace;  // the sweep's candidates and the final choice, line by line (core/trace.hpp)
};

struct GeometryFrame {
  // Rows: the canonical X (left), Y (up), Z (forward) axes in source coordinates, so canonical
  // coordinates are R * p (a row-vector matrix V maps to V * R^T). A proper rotation.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double symmetry_error = 0.0;  // relative (bbox diagonal) residual of the symmetry plane
  double confidence = 0.0;      // in [0, 1], see the file comment
  double ground_confidence = 0.0;
  double sign_confidence = 0.0;
  double ground_margin = 0.0;   // centroid's distance inside the contact hull / size (negative: outside)
  int contacts = 0;             // contact vertices of the chosen ground
  double refine_deg = 0.0;      // angle between the swept up and the refined ground normal
  double score[2] = {0, 0};     // guess_class score of the best class, chosen sign and the other
  CharacterClass guessed = CharacterClass::Unknown;
  // The curve skeleton the forward sign was decided on, of the mesh in the chosen frame as
  // place_in_frame(V, rotation) puts it (source units): rigging reuses it instead of contracting
  // the mesh again.
  CurveSkeleton skeleton;
  std::string method = "principal axes plus symmetry";
  std::string reason;           // one line for the CLI
};

// V is #V by 3, F is #F by 3: one closed, oriented component (the curve skeleton's requirement).
// Fails with BadInput when the mesh is empty or no template embeds in either forward sign.
Result<GeometryFrame> geometry_frame(const MatrixX3d& V, const MatrixX3i& F,
                                     const GeometryFrameOptions& opts = {});

// The placement used with the frame: rotated by R (rows as above), centred on x and z by the
// bounding box, resting on y = 0. #V by 3.
MatrixX3d place_in_frame(const MatrixX3d& V, const Eigen::Matrix3d& R);

}  // namespace chimera
