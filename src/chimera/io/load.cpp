// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/load.hpp"

#include <cstring>
#include <fstream>
#include <map>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

enum class Format { Glb, Gltf, Iqm, Off, Bvh, Assimp, Unknown };

Format sniff(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[64] = {};
  in.read(head, sizeof head);
  const std::string h(head, static_cast<size_t>(in.gcount()));
  const std::string ext = lower_extension(path);
  if (h.rfind("glTF", 0) == 0) return Format::Glb;
  if (h.rfind("INTERQUAKEMODEL", 0) == 0) return Format::Iqm;
  // ASCII headers may follow a byte-order mark or white space.
  size_t i = h.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (i < h.size() && std::isspace(static_cast<unsigned char>(h[i]))) ++i;
  const std::string t = h.substr(i);
  if (t.rfind("HIERARCHY", 0) == 0) return Format::Bvh;
  for (const char* off : {"OFF", "COFF", "NOFF", "CNOFF", "STOFF", "4OFF"})
    if (t.rfind(off, 0) == 0) return Format::Off;
  if (ext == "gltf") return Format::Gltf;
  if (ext == "glb") return Format::Glb;  // wrong magic: the glTF reader reports it
  if (ext == "iqm") return Format::Iqm;
  if (ext == "off") return Format::Off;
  if (ext == "bvh") return Format::Bvh;
  for (const char* e : {"fbx", "dae", "x", "obj", "ply", "stl", "3ds", "blend", "md5mesh", "ms3d", "smd"})
    if (ext == e) return Format::Assimp;
  return Format::Unknown;
}

Result<RiggedModel> read_any(const fs::path& path, bool sibling_animations, std::vector<std::string>* warnings) {
  switch (sniff(path)) {
    case Format::Glb:
    case Format::Gltf: return read_gltf(path);
    case Format::Iqm: return read_iqm(path, sibling_animations);
    case Format::Off: return read_off(path);
    case Format::Bvh: return read_bvh(path, warnings);
    case Format::Assimp: return read_with_assimp(path);
    case Format::Unknown: break;
  }
  return bad_input(path.string(), "not a model file chimera can read (supported: " +
                                      std::string(supported_input_formats()) + ")");
}

// Clips of `from` re-indexed onto `to` by joint name; channels of joints `to` lacks are dropped.
std::vector<Clip> remap_clips(const std::vector<Clip>& clips, const Skeleton& from, const Skeleton& to) {
  std::vector<Clip> out;
  for (const auto& c : clips) {
    Clip r;
    r.name = c.name;
    for (const auto& ch : c.channels) {
      const int j = to.find(from.joints[ch.joint].name);
      if (j < 0) continue;
      JointAnimation a = ch;
      a.joint = j;
      r.channels.push_back(std::move(a));
    }
    if (!r.channels.empty()) out.push_back(std::move(r));
  }
  return out;
}

Status attach_clip_file(RiggedModel& m, const fs::path& file) {
  if (!m.rigged()) return bad_input(file.string(), "cannot attach clips to a model without a skeleton");
  std::vector<Clip> clips;
  if (sniff(file) == Format::Iqm) {
    auto r = read_iqm_clips(file, m.skeleton);
    if (!r) return r.error();
    clips = std::move(r.value());
  } else {
    auto r = read_any(file, false, nullptr);
    if (!r) return r.error();
    clips = remap_clips(r->clips, r->skeleton, m.skeleton);
  }
  if (clips.empty()) return bad_input(file.string(), "no clip in this file animates a joint of the model");
  for (auto& c : clips) {
    std::string name = c.name.empty() ? file.stem().string() : c.name;
    // Keep clip names unique: the glTF viewers and our CLI look clips up by name.
    std::string unique = name;
    for (int k = 2; m.find_clip(unique); ++k) unique = name + "." + std::to_string(k);
    c.name = unique;
    m.clips.push_back(std::move(c));
  }
  return Status();
}

}  // namespace

std::vector<fs::path> input_files(const fs::path& path, const LoadOptions& opts) {
  std::vector<fs::path> files{path};
  if (opts.sibling_animations && sniff(path) == Format::Iqm)
    for (auto& f : iqm_attached_files(path)) files.push_back(std::move(f));
  for (const auto& f : opts.extra_clips) files.push_back(f);
  return files;
}

const char* supported_input_formats() {
  return "glb, gltf, iqm, off, bvh, fbx, dae, x, obj, ply, stl";
}

Result<RiggedModel> load_model(const fs::path& path, const LoadOptions& opts) {
  auto r = load_model_with_warnings(path, opts);
  if (!r) return r.error();
  return std::move(r->model);
}

Result<LoadedModel> load_model_with_warnings(const fs::path& path, const LoadOptions& opts) {
  std::error_code ec;
  LoadedModel out;
  if (!fs::exists(path, ec)) return bad_input(path.string(), "no such file");
  if (fs::is_directory(path, ec)) return bad_input(path.string(), "is a directory, not a model file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size == 0) return bad_input(path.string(), "empty file");
  if (!ec && opts.max_file_bytes && size > opts.max_file_bytes)
    return bad_input(path.string(), "file of " + std::to_string(size) + " bytes exceeds the input limit of " +
                                        std::to_string(opts.max_file_bytes) + " bytes");
  auto r = read_any(path, opts.sibling_animations, &out.warnings);
  if (!r) return r.error();
  RiggedModel& m = r.value();
  for (const auto& f : opts.extra_clips)
    if (Status s = attach_clip_file(m, f); !s) return s.error();
  auto checked = guard(path.string(), [&]() -> RiggedModel {
    if (m.mesh.V.rows() && m.mesh.F.rows()) weld_model(m);
    if (m.meta.source_file.empty()) m.meta.source_file = path.string();
    if (m.meta.name.empty()) m.meta.name = path.stem().string();
    // A BVH is a skeleton with motion and no surface: valid as a clip source only.
    const bool motion_only = m.mesh.F.rows() == 0 && m.rigged() && !m.clips.empty();
    if (!motion_only)
      if (auto e = validate_model(m); !e.empty()) throw InputError(e);
    return std::move(m);
  });
  if (!checked) return checked.error();
  out.model = std::move(checked.value());
  return out;
}

}  // namespace chimera::io
