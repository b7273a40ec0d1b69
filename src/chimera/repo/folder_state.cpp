// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/repo/folder_state.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

namespace chimera::repo {

namespace fs = std::filesystem;

namespace {

std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// The JSON chunk of a binary glTF (header: magic, version, length; chunk 0: length, "JSON"), or
// null when the file is not one. At most 64 MiB is read.
nlohmann::json glb_json(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char head[20];
  if (!in.read(reinterpret_cast<char*>(head), sizeof head)) return nullptr;
  if (std::memcmp(head, "glTF", 4) != 0 || le32(head + 4) != 2 || std::memcmp(head + 16, "JSON", 4) != 0)
    return nullptr;
  const std::uint32_t n = le32(head + 12);
  if (n == 0 || n > (64u << 20)) return nullptr;
  std::string text(n, '\0');
  if (!in.read(text.data(), n)) return nullptr;
  return nlohmann::json::parse(text, nullptr, false);
}

}  // namespace

bool is_entry_file(const fs::path& file) {
  if (file.extension() != ".glb") return false;
  const nlohmann::json g = glb_json(file);
  if (!g.is_object() || !g.contains("scenes") || !g["scenes"].is_array() || g["scenes"].empty()) return false;
  size_t scene = 0;
  if (g.contains("scene") && g["scene"].is_number_unsigned()) scene = g["scene"].get<size_t>();
  if (scene >= g["scenes"].size()) return false;
  const nlohmann::json& s = g["scenes"][scene];
  const nlohmann::json* e = &s;
  for (const char* key : {"extras", "chimera", "entry", "name"}) {
    if (!e->is_object() || !e->contains(key)) return false;
    e = &(*e)[key];
  }
  return e->is_string() && e->get<std::string>() == file.stem().string();
}

FolderState inspect_folder(const fs::path& dir) {
  FolderState s;
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (ec || st.type() == fs::file_type::not_found) return s;
  if (st.type() != fs::file_type::directory) {
    s.kind = FolderKind::NotDirectory;
    return s;
  }
  if (fs::exists(dir / "index.sqlite", ec)) {
    s.kind = FolderKind::Repository;
    return s;
  }
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec) && is_entry_file(it->path())) s.entry_files.push_back(it->path().filename().string());
    else ++s.other_files;
  }
  if (!s.entry_files.empty()) s.kind = FolderKind::EntriesNoIndex;
  else if (s.other_files > 0 || ec) s.kind = FolderKind::Foreign;
  else s.kind = FolderKind::Empty;
  return s;
}

std::string folder_refusal(const fs::path& dir, const FolderState& s, bool create) {
  const std::string d = dir.string();
  switch (s.kind) {
    case FolderKind::Absent:
    case FolderKind::Empty:
      return create ? "" : "not a chimera repository (no index.sqlite)";
    case FolderKind::Repository:
      return "";
    case FolderKind::NotDirectory:
      return "exists and is not a directory";
    case FolderKind::EntriesNoIndex:
      return "the repository index (index.sqlite) is missing, " + std::to_string(s.entry_files.size()) +
             " entry file(s) are here; rebuild it with `chimera repo reindex " + d + "`";
    case FolderKind::Foreign:
      return "not a chimera repository, and not empty (" + std::to_string(s.other_files) +
             " item(s)); use a new folder, or adopt the models in it with `chimera repo init " + d + " --adopt`";
  }
  return "";
}

}  // namespace chimera::repo
