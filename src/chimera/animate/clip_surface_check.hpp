// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Does a clip keep the body whole? Samples the clip, skins the mesh at each instant (core's linear
// blend skinning, what glTF viewers do) and measures two things a torn or ribboned surface shows:
// the largest edge stretch (skinned length / rest length) and the largest distance a vertex drifts
// away from the rigid bones that carry it. Every command that writes a clip runs it (issue 24).
#include <string>
#include <vector>

#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct SurfaceCheckOptions {
  // Instants sampled: duration * samples_per_second + 1, at least min_samples, at most
  // max_samples, evenly spaced from 0 to the duration (both included). Ours: 24 at least (issue
  // 24), 10 per second so a 8 s capture is seen every 0.1 s, 400 at most (~0.4 s for a 20k-vertex
  // mesh).
  int min_samples = 24;
  double samples_per_second = 10.0;
  int max_samples = 400;
  // The largest edge stretch a written clip may have. Ours: 8, above the bundled artist clips'
  // 6.2 (CesiumMan's walk 6.1, the Fox's run 5.8) and far below a ribboned mesh (tens to hundreds).
  double max_stretch = 8.0;
  // Rest edges shorter than this fraction of the mesh's largest extent are not measured (welded
  // seams and degenerate triangles would divide by ~0).
  double min_edge = 1e-6;
  // The skin as a glb stores it (io::SaveOptions::max_influences, 4): each vertex's largest weights,
  // renormalized, as the writer keeps them; where bone heat spreads a vertex over more joints the
  // cut is what viewers play, and what tears. 0 measures every weight.
  int max_influences = 4;
};

struct SurfaceCheck {
  std::string clip;
  int samples = 0;
  double duration = 0.0;
  // Largest skinned / rest edge length over all edges and instants; when, and the joint with the
  // largest weight on that edge.
  double max_stretch = 1.0;
  double stretch_time = 0.0;
  std::string stretch_joint;
  // Largest growth of a vertex's distance to its bone chain (the rest segments from each joint
  // weighting it to that joint's children, carried rigidly by the joint): posed distance minus rest
  // distance, in model units and as a fraction of the rest mesh's height (largest extent).
  double bone_distance = 0.0;
  double bone_distance_height = 0.0;
  double bone_distance_time = 0.0;
  std::string bone_distance_joint;
  bool passed(const SurfaceCheckOptions& o) const { return max_stretch <= o.max_stretch; }
};

// The check of `clip` on the rigged, skinned model m (m.mesh in the bind pose, m.weights). A model
// without mesh or skeleton gives an empty check (stretch 1). Does not fail.
SurfaceCheck clip_surface_check(const RiggedModel& m, const Clip& clip, const SurfaceCheckOptions& o = {});

// Checks every clip and source clip of m; the first whose stretch exceeds o.max_stretch is a
// BadInput error "clip 'NAME' stretches an edge X.Xx its rest length at t = T s (joint J), over
// the limit L". On success, the checks in the order clips then source clips.
Result<std::vector<SurfaceCheck>> check_model_clips(const RiggedModel& m, const SurfaceCheckOptions& o = {});

// The error above for one failed check (file left empty for the caller to fill).
Error surface_check_error(const SurfaceCheck& c, const SurfaceCheckOptions& o);

}  // namespace chimera
