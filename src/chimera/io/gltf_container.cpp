// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/gltf_container.hpp"

#include <cstdint>

#include "chimera/core/status.hpp"
#include "chimera/io/gltf_errors.hpp"

namespace chimera::io {

using namespace gltf_detail;

namespace fs = std::filesystem;
namespace tg = tinygltf;
using nlohmann::json;

namespace {

std::uint32_t le32(const std::vector<std::uint8_t>& b, size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

constexpr std::uint32_t kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;

std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string first_line(std::string s) {
  while (!s.empty() && (s.front() == '\n' || s.front() == ' ')) s.erase(0, 1);
  s = s.substr(0, s.find('\n'));
  while (!s.empty() && (s.back() == '.' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "tinygltf could not read the file" : s;
}

}  // namespace

std::string check_glb_container(const std::vector<std::uint8_t>& b) {
  const size_t n = b.size();
  if (n < 12) fail("truncated glb: " + std::to_string(n) + " bytes, shorter than the 12-byte header");
  if (std::memcmp(b.data(), "glTF", 4) != 0) fail("not a glTF binary (wrong magic number, expected 'glTF')");
  const std::uint32_t version = le32(b, 4), length = le32(b, 8);
  if (version != 2) fail("unsupported glb container version " + std::to_string(version) + " (only glTF 2.0 is read)");
  if (length > n) fail("truncated glb: header says " + std::to_string(length) + " bytes, file has " + std::to_string(n));
  if (length < 20) fail("truncated glb: no JSON chunk");
  const std::uint64_t json_len = le32(b, 12);
  if (le32(b, 16) != kChunkJson) fail("malformed glb: the first chunk is not JSON");
  if (20 + json_len > length)
    fail("truncated glb: JSON chunk of " + std::to_string(json_len) + " bytes runs past the end of the file");
  const std::uint64_t at = 20 + json_len;
  if (at < length) {
    if (at + 8 > length) fail("truncated glb: incomplete BIN chunk header");
    const std::uint64_t bin_len = le32(b, at);
    if (le32(b, at + 4) != kChunkBin) fail("malformed glb: the second chunk is not BIN");
    if (at + 8 + bin_len > length)
      fail("truncated glb: BIN chunk of " + std::to_string(bin_len) + " bytes runs past the end of the file");
  }
  return std::string(reinterpret_cast<const char*>(b.data()) + 20, json_len);
}

// Missing external files and unsupported compression get their own message before tinygltf
// reports them in its own words.
void precheck_json(const std::string& text, const fs::path& base_dir) {
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) fail("the glTF JSON does not parse");
  if (!doc.is_object()) fail("the glTF JSON is not an object");
  if (doc.contains("extensionsRequired") && doc["extensionsRequired"].is_array())
    for (const auto& e : doc["extensionsRequired"])
      if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression")
        fail("the file requires " + e.get<std::string>() + ", which chimera cannot decode");
  for (const char* kind : {"buffers", "images"}) {
    if (!doc.contains(kind) || !doc[kind].is_array()) continue;
    const json& arr = doc[kind];
    for (size_t i = 0; i < arr.size(); ++i) {
      if (!arr[i].is_object() || !arr[i].contains("uri") || !arr[i]["uri"].is_string()) continue;
      const std::string uri = arr[i]["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      std::error_code ec;
      const fs::path p = base_dir / percent_decode(uri);
      if (!fs::is_regular_file(p, ec))
        fail(std::string("missing external ") + (kind[0] == 'b' ? "buffer" : "image") + " '" + uri + "' (" + kind +
             "[" + std::to_string(i) + "])");
    }
  }
}

tg::Model load_with_tinygltf(const fs::path& path, const std::vector<std::uint8_t>& bytes, bool binary) {
  if (bytes.size() > 0xFFFFFFF0u) fail("file is larger than 4 GB, the glTF limit");
  const fs::path base = path.parent_path();
  // A .gltf may start with a byte-order mark, which tinygltf's JSON parser rejects.
  const size_t skip = !binary && bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF ? 3 : 0;
  precheck_json(binary ? check_glb_container(bytes) : std::string(bytes.begin() + static_cast<long>(skip), bytes.end()),
                base);
  tg::TinyGLTF loader;
  loader.SetImageLoader(&keep_encoded_image, nullptr);
  tg::Model g;
  std::string err, warn;
  bool ok;
  if (binary) {
    ok = loader.LoadBinaryFromMemory(&g, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()),
                                     base.string());
  } else {
    ok = loader.LoadASCIIFromString(&g, &err, &warn, reinterpret_cast<const char*>(bytes.data()) + skip,
                                    static_cast<unsigned>(bytes.size() - skip), base.string());
  }
  if (!ok) fail(first_line(err.empty() ? warn : err));
  return g;
}

}  // namespace chimera::io
