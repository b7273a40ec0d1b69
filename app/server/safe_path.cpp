// SPDX-License-Identifier: GPL-3.0-or-later
#include "safe_path.hpp"

#include <algorithm>
#include <cctype>

#include "chimera/core/file.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;

std::string refuse_raw_target(const std::string& raw_target) {
  const std::string path = raw_target.substr(0, raw_target.find('?'));
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  // Encoded '.', '/', '\' and NUL have no business in our asset or entry names; '%25' would let a
  // second decoder see any of them.
  for (const char* enc : {"%2e", "%2f", "%5c", "%00", "%25"})
    if (lower.find(enc) != std::string::npos) return std::string("encoded '") + enc + "' in the path";
  if (path.find('\\') != std::string::npos) return "backslash in the path";
  return "";
}

PathCheck resolve_under(const fs::path& root, const std::string& raw_target, const std::string& relative) {
  if (std::string why = refuse_raw_target(raw_target); !why.empty()) return {400, why, {}};
  if (relative.find('\0') != std::string::npos) return {400, "NUL byte in the path", {}};
  if (relative.find('\\') != std::string::npos) return {400, "backslash in the path", {}};
  if (!relative.empty() && relative.front() == '/') return {400, "absolute path", {}};
  size_t start = 0;
  while (start <= relative.size()) {
    size_t end = relative.find('/', start);
    if (end == std::string::npos) end = relative.size();
    const std::string seg = relative.substr(start, end - start);
    if (seg == ".." || seg == ".") return {400, "'" + seg + "' segment in the path", {}};
    if (seg.empty() && end != relative.size()) return {400, "empty segment in the path", {}};
    start = end + 1;
  }
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return {404, "not found", {}};
  // weakly_canonical resolves every symlink that exists, so a link inside the root that points
  // elsewhere lands outside the prefix.
  const fs::path full = fs::weakly_canonical(base / relative, ec);
  if (ec) return {404, "not found", {}};
  const std::string b = base.string(), f = full.string();
  if (f.size() <= b.size() || f.compare(0, b.size(), b) != 0 || f[b.size()] != '/')
    return {403, "outside the served directory", {}};
  if (!fs::is_regular_file(full, ec)) return {404, "not found", {}};
  return {200, "", full};
}

const char* content_type(const fs::path& p) {
  const std::string e = lower_extension(p);
  if (e == "html") return "text/html; charset=utf-8";
  if (e == "js" || e == "mjs") return "text/javascript; charset=utf-8";
  if (e == "css") return "text/css; charset=utf-8";
  if (e == "png") return "image/png";
  if (e == "svg") return "image/svg+xml";
  if (e == "ico") return "image/x-icon";
  if (e == "glb") return "model/gltf-binary";
  if (e == "json") return "application/json";
  if (e == "3mf") return "model/3mf";
  if (e == "stl") return "model/stl";
  return "application/octet-stream";
}

}  // namespace chimera::studio
