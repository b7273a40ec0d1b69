// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A rigged model: mesh, skeleton, skin weights, clips, materials and the metadata later stages fill.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "chimera/core/animation.hpp"
#include "chimera/core/mesh.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/core/skin.hpp"

namespace chimera {

struct Image {
  std::string name;
  std::string mime_type;          // "image/png" or "image/jpeg"
  std::vector<std::uint8_t> bytes;  // the encoded file, kept as-is
};

struct Material {
  std::string name;
  Eigen::Vector4d base_color = Eigen::Vector4d::Ones();
  int base_color_image = -1;  // index into RiggedModel::images
  double metallic = 0.0;
  double roughness = 1.0;
  bool double_sided = false;
};

// Reflection plane n . x = d with its residual (RMS distance of mirrored points, model units).
struct SymmetryPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double offset = 0.0;
  double error = 0.0;
};

struct Part {
  std::string label;                       // "head", "arm.L", ...
  std::vector<int> joints;                 // joint chain, root first
  std::vector<int> faces;                  // faces of Mesh::F in this part
  std::vector<std::vector<int>> boundary_loops;  // vertex loops where the part meets the rest
};

enum class CharacterClass { Unknown, Humanoid, Quadruped, Bird };
const char* to_string(CharacterClass c);
std::optional<CharacterClass> parse_character_class(const std::string& s);

// What a repository records of an entry beside the model itself, stored in the entry's own glb so
// that the index can be rebuilt from the files (`chimera repo reindex`). Set by
// repo::Repository::add; cleared when an entry is loaded, so it never travels into other models.
struct EntryProvenance {
  std::string name;          // the entry's name; a file counts as that entry only under NAME.glb
  std::string source_hash;   // SHA-256 over the source file and its attached animation files
  double ingest_seconds = 0.0;
  std::string timings_json = "{}";
  std::string report_json = "{}";
};

struct Metadata {
  std::string name;
  CharacterClass character_class = CharacterClass::Unknown;
  std::string source_file;
  double unit_scale = 1.0;       // model units per source unit (normalization factor)
  double metres_per_unit = 1.0;  // physical size of one model unit when known (glTF: 1 m)
  std::optional<SymmetryPlane> symmetry;
  std::vector<Part> parts;
  std::optional<EntryProvenance> entry;  // only in a repository entry's own file
};

// A clip of a merged model's source: channels only on the joints that came from that source,
// indexed in the merged skeleton. Kept apart from RiggedModel::clips because it poses only a part.
struct SourceClip {
  std::string source;  // Metadata::name of the source model
  Clip clip;
};

struct RiggedModel {
  Mesh mesh;
  Skeleton skeleton;    // may be empty for a static mesh
  SkinWeights weights;  // #V by #J; empty when the skeleton is
  std::vector<Clip> clips;
  std::vector<SourceClip> source_clips;  // the donors' motion (merge keeps it, animate plays it)
  std::vector<Material> materials;
  std::vector<Image> images;
  Metadata meta;

  bool rigged() const { return !skeleton.empty(); }
  const Clip* find_clip(const std::string& name) const;
};

// Welds vertices with bit-identical positions (as glTF/IQM split them at seams), carrying the
// corner attributes along and averaging the skin weights of merged vertices. Returns old -> new.
std::vector<int> weld_model(RiggedModel& m);

// Empty string if every part is consistent (mesh, skeleton, weights sizes, clips); else the problem.
std::string validate_model(const RiggedModel& m);

}  // namespace chimera
