// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/model.hpp"

#include "chimera/core/topology.hpp"

namespace chimera {

const char* to_string(CharacterClass c) {
  switch (c) {
    case CharacterClass::Humanoid: return "humanoid";
    case CharacterClass::Quadruped: return "quadruped";
    case CharacterClass::Bird: return "bird";
    case CharacterClass::Unknown: break;
  }
  return "unknown";
}

std::optional<CharacterClass> parse_character_class(const std::string& s) {
  if (s == "humanoid") return CharacterClass::Humanoid;
  if (s == "quadruped") return CharacterClass::Quadruped;
  if (s == "bird") return CharacterClass::Bird;
  if (s == "unknown") return CharacterClass::Unknown;
  return std::nullopt;
}

const Clip* RiggedModel::find_clip(const std::string& name) const {
  for (const auto& c : clips)
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<int> weld_model(RiggedModel& m) {
  const int old_n = m.mesh.num_vertices();
  auto old_to_new = weld_vertices(m.mesh, 0.0);
  if (m.rigged() && m.weights.rows() == old_n) {
    std::vector<Eigen::Triplet<double>> trip;
    for (int v = 0; v < old_n; ++v)
      for (SkinWeights::InnerIterator it(m.weights, v); it; ++it)
        trip.emplace_back(old_to_new[v], static_cast<int>(it.col()), it.value());
    SkinWeights w(m.mesh.num_vertices(), m.weights.cols());
    w.setFromTriplets(trip.begin(), trip.end());
    normalize_weights(w);
    m.weights = std::move(w);
  }
  return old_to_new;
}

std::string validate_model(const RiggedModel& m) {
  if (auto e = validate_mesh(m.mesh); !e.empty()) return e;
  if (auto e = validate_skeleton(m.skeleton); !e.empty()) return e;
  if (m.rigged()) {
    if (m.weights.rows() != m.mesh.V.rows() || m.weights.cols() != m.skeleton.size())
      return "skin weights are " + std::to_string(m.weights.rows()) + " by " + std::to_string(m.weights.cols()) +
             " for " + std::to_string(m.mesh.V.rows()) + " vertices and " + std::to_string(m.skeleton.size()) +
             " joints";
    if (auto e = validate_weights(m.weights, 1e-4); !e.empty()) return e;
  }
  for (const auto& c : m.clips)
    if (auto e = validate_clip(c, m.skeleton.size()); !e.empty()) return e;
  for (const auto& c : m.source_clips)
    if (auto e = validate_clip(c.clip, m.skeleton.size()); !e.empty()) return "source clip of " + c.source + ": " + e;
  if (m.mesh.FM.size())
    for (int i = 0; i < m.mesh.FM.size(); ++i)
      if (m.mesh.FM[i] < 0 || m.mesh.FM[i] >= static_cast<int>(m.materials.size()))
        return "face material index out of range";
  for (const auto& mat : m.materials)
    if (mat.base_color_image >= static_cast<int>(m.images.size())) return "material references a missing image";
  return "";
}

}  // namespace chimera
