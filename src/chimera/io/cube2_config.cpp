// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/cube2_config.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <set>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

std::vector<std::string> cfg_words(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    if (std::isspace(static_cast<unsigned char>(line[i]))) { ++i; continue; }
    if (line.compare(i, 2, "//") == 0) break;
    std::string w;
    if (line[i] == '"') {
      const std::size_t end = line.find('"', i + 1);
      w = line.substr(i + 1, end == std::string::npos ? std::string::npos : end - i - 1);
      i = end == std::string::npos ? line.size() : end + 1;
    } else {
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i])) && line.compare(i, 2, "//") != 0)
        w += line[i++];
    }
    out.push_back(std::move(w));
  }
  return out;
}

std::string strip_texture_flags(std::string s) {
  while (!s.empty() && s[0] == '<') {
    const std::size_t end = s.find('>');
    if (end == std::string::npos) break;
    s.erase(0, end + 1);
  }
  return s;
}

CubeConfig read_cube_configs(const fs::path& folder) {
  CubeConfig cfg;
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file(ec) && lower_extension(e.path()) == "cfg") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::set<std::string> seen;
  for (const auto& file : files) {
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      std::size_t b = line.find_first_not_of(" \t");
      if (b == std::string::npos) continue;
      // Authors disable an animation by commenting its iqmanim line out while the file still ships
      // beside the model (snoutx10k's punch); such a file is still one of the model's clips.
      std::string body = line.substr(b);
      if (body.rfind("//", 0) == 0) {
        body.erase(0, body.find_first_not_of("/ \t"));
        if (body.rfind("iqmanim", 0) != 0) continue;
      }
      const auto w = cfg_words(body);
      if (w.size() >= 3 && w[0] == "iqmskin") {
        const std::string tex = strip_texture_flags(w[2]);
        if (!tex.empty() && !cfg.skins.count(w[1])) cfg.skins[w[1]] = tex;
      } else if (w.size() >= 3 && w[0] == "iqmanim") {
        if (seen.insert(w[2]).second) cfg.anim_files.push_back(w[2]);
      }
    }
  }
  return cfg;
}

fs::path resolve_beside(const fs::path& folder, const std::string& name) {
  std::error_code ec;
  if (name.empty()) return {};
  for (const fs::path& p : {folder / name, folder / fs::path(name).filename()})
    if (fs::is_regular_file(p, ec)) return p;
  return {};
}

std::optional<Image> read_image(const fs::path& p) {
  auto r = read_file_bytes(p);
  if (!r) return std::nullopt;
  Image img;
  img.name = p.filename().string();
  img.bytes = std::move(r.value());
  const auto& b = img.bytes;
  if (b.size() > 8 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0) img.mime_type = "image/png";
  else if (b.size() > 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) img.mime_type = "image/jpeg";
  else return std::nullopt;
  return img;
}

}  // namespace chimera::io
