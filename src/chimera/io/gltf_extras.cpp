// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/gltf_extras.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "chimera/core/status.hpp"

namespace chimera::io {

using nlohmann::json;

bool keep_encoded_image(tinygltf::Image* image, int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView >= 0) return true;
  if (bytes && size > 0) image->image.assign(bytes, bytes + size);
  if (image->mimeType.empty()) image->mimeType = sniff_image_mime(image->image.data(), image->image.size());
  image->width = image->height = -1;
  image->component = -1;
  return true;
}

std::string sniff_image_mime(const unsigned char* b, size_t n) {
  if (n >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  return "";
}

json to_json(const tinygltf::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsReal()) return v.Get<double>();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    json a = json::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(to_json(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsObject()) {
    json o = json::object();
    for (const auto& k : v.Keys()) o[k] = to_json(v.Get(k));
    return o;
  }
  return nullptr;
}

tinygltf::Value to_value(const json& j) {
  switch (j.type()) {
    case json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: {
      // tinygltf's integers are 32-bit; larger ones survive as doubles.
      const auto i = j.get<long long>();
      if (i >= INT32_MIN && i <= INT32_MAX) return tinygltf::Value(static_cast<int>(i));
      return tinygltf::Value(static_cast<double>(i));
    }
    case json::value_t::number_float: return tinygltf::Value(j.get<double>());
    case json::value_t::string: return tinygltf::Value(j.get<std::string>());
    case json::value_t::array: {
      tinygltf::Value::Array a;
      a.reserve(j.size());
      for (const auto& e : j) a.push_back(to_value(e));
      return tinygltf::Value(std::move(a));
    }
    case json::value_t::object: {
      tinygltf::Value::Object o;
      for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = to_value(it.value());
      return tinygltf::Value(std::move(o));
    }
    default: return tinygltf::Value();
  }
}

json metadata_to_json(const Metadata& meta) {
  json j;
  j["version"] = 1;
  j["name"] = meta.name;
  j["class"] = to_string(meta.character_class);
  if (!meta.source_file.empty()) j["source_file"] = meta.source_file;
  j["unit_scale"] = meta.unit_scale;
  j["metres_per_unit"] = meta.metres_per_unit;
  if (meta.symmetry) {
    const auto& s = *meta.symmetry;
    j["symmetry"] = {{"normal", {s.normal.x(), s.normal.y(), s.normal.z()}}, {"offset", s.offset}, {"error", s.error}};
  }
  json parts = json::array();
  for (const auto& p : meta.parts)
    parts.push_back({{"label", p.label}, {"joints", p.joints}, {"faces", p.faces}, {"boundary_loops", p.boundary_loops}});
  if (!parts.empty()) j["parts"] = parts;
  if (meta.entry) {
    const EntryProvenance& e = *meta.entry;
    j["entry"] = {{"name", e.name},
                  {"source_hash", e.source_hash},
                  {"ingest_seconds", e.ingest_seconds},
                  {"timings", json::parse(e.timings_json, nullptr, false)},
                  {"report", json::parse(e.report_json, nullptr, false)}};
  }
  return j;
}

namespace {

[[noreturn]] void bad_field(const std::string& field, const char* expected) {
  throw InputError("scene extras chimera." + field + " is not " + expected);
}

double number(const json& j, const std::string& field) {
  if (!j.is_number()) bad_field(field, "a number");
  const double d = j.get<double>();
  if (!std::isfinite(d)) bad_field(field, "a finite number");
  return d;
}

std::string text(const json& j, const std::string& field) {
  if (!j.is_string()) bad_field(field, "a string");
  return j.get<std::string>();
}

std::vector<int> indices(const json& j, const std::string& field) {
  if (!j.is_array()) bad_field(field, "an array of indices");
  std::vector<int> out;
  out.reserve(j.size());
  for (const auto& e : j) {
    if (!e.is_number_integer() || e.get<long long>() < 0 || e.get<long long>() > INT32_MAX)
      bad_field(field, "an array of non-negative integers");
    out.push_back(static_cast<int>(e.get<long long>()));
  }
  return out;
}

}  // namespace

Metadata metadata_from_json(const json& j) {
  Metadata m;
  if (!j.is_object()) bad_field("", "an object");
  if (j.contains("name")) m.name = text(j["name"], "name");
  if (j.contains("class")) {
    const auto c = parse_character_class(text(j["class"], "class"));
    if (!c) bad_field("class", "one of humanoid, quadruped, bird, unknown");
    m.character_class = *c;
  }
  if (j.contains("source_file")) m.source_file = text(j["source_file"], "source_file");
  if (j.contains("unit_scale")) m.unit_scale = number(j["unit_scale"], "unit_scale");
  if (j.contains("metres_per_unit")) m.metres_per_unit = number(j["metres_per_unit"], "metres_per_unit");
  if (j.contains("symmetry")) {
    const json& s = j["symmetry"];
    if (!s.is_object()) bad_field("symmetry", "an object");
    SymmetryPlane p;
    if (s.contains("normal")) {
      const json& n = s["normal"];
      if (!n.is_array() || n.size() != 3) bad_field("symmetry.normal", "an array of 3 numbers");
      for (int i = 0; i < 3; ++i) p.normal[i] = number(n[i], "symmetry.normal");
    }
    if (s.contains("offset")) p.offset = number(s["offset"], "symmetry.offset");
    if (s.contains("error")) p.error = number(s["error"], "symmetry.error");
    m.symmetry = p;
  }
  if (j.contains("parts")) {
    const json& parts = j["parts"];
    if (!parts.is_array()) bad_field("parts", "an array");
    for (size_t i = 0; i < parts.size(); ++i) {
      const json& pj = parts[i];
      const std::string f = "parts[" + std::to_string(i) + "]";
      if (!pj.is_object()) bad_field(f, "an object");
      Part p;
      if (pj.contains("label")) p.label = text(pj["label"], f + ".label");
      if (pj.contains("joints")) p.joints = indices(pj["joints"], f + ".joints");
      if (pj.contains("faces")) p.faces = indices(pj["faces"], f + ".faces");
      if (pj.contains("boundary_loops")) {
        const json& loops = pj["boundary_loops"];
        if (!loops.is_array()) bad_field(f + ".boundary_loops", "an array");
        for (const auto& l : loops) p.boundary_loops.push_back(indices(l, f + ".boundary_loops"));
      }
      m.parts.push_back(std::move(p));
    }
  }
  if (j.contains("entry")) {
    const json& e = j["entry"];
    if (!e.is_object()) bad_field("entry", "an object");
    EntryProvenance p;
    if (e.contains("name")) p.name = text(e["name"], "entry.name");
    if (e.contains("source_hash")) p.source_hash = text(e["source_hash"], "entry.source_hash");
    if (e.contains("ingest_seconds")) p.ingest_seconds = number(e["ingest_seconds"], "entry.ingest_seconds");
    if (e.contains("timings") && e["timings"].is_object()) p.timings_json = e["timings"].dump();
    if (e.contains("report") && e["report"].is_object()) p.report_json = e["report"].dump();
    m.entry = std::move(p);
  }
  return m;
}

}  // namespace chimera::io
