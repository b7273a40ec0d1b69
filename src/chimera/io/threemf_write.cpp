// SPDX-License-Identifier: GPL-3.0-or-later
// 3MF core specification 1.3: [Content_Types].xml, _rels/.rels and 3D/3dmodel.model in a zip.
#include <zip.h>

#include <charconv>
#include <cmath>
#include <deque>

#include "chimera/core/file.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/threemf.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kContentTypes =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n"
    " <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n"
    " <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n"
    "</Types>\n";

constexpr const char* kRels =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n"
    " <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
    "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n"
    "</Relationships>\n";

std::string xml_escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0 attribute values.
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t') out += c;
    }
  }
  return out;
}

void put(std::string& s, double x) {
  char buf[32];
  // Float precision: what slicers keep, and half the text of shortest doubles.
  const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<float>(x));
  s.append(buf, r.ptr);
}

void put(std::string& s, int i) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, i);
  s.append(buf, r.ptr);
}

void append_object(std::string& s, const Mesh& welded, int id, const std::string& name) {
  s += "  <object id=\"";
  put(s, id);
  s += "\" type=\"model\" name=\"" + xml_escape(name) + "\">\n   <mesh>\n    <vertices>\n";
  for (int v = 0; v < welded.num_vertices(); ++v) {
    s += "     <vertex x=\"";
    put(s, welded.V(v, 0));
    s += "\" y=\"";
    put(s, welded.V(v, 1));
    s += "\" z=\"";
    put(s, welded.V(v, 2));
    s += "\"/>\n";
  }
  s += "    </vertices>\n    <triangles>\n";
  for (int f = 0; f < welded.num_faces(); ++f) {
    s += "     <triangle v1=\"";
    put(s, welded.F(f, 0));
    s += "\" v2=\"";
    put(s, welded.F(f, 1));
    s += "\" v3=\"";
    put(s, welded.F(f, 2));
    s += "\"/>\n";
  }
  s += "    </triangles>\n   </mesh>\n  </object>\n";
}

Status write_zip(const fs::path& tmp, const fs::path& path, const std::vector<std::pair<std::string, std::string>>& parts) {
  int err = 0;
  zip_t* za = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  if (!za) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    std::string msg = std::string("cannot create 3MF package: ") + zip_error_strerror(&ze);
    zip_error_fini(&ze);
    return internal_error(path.string(), msg);
  }
  for (const auto& [name, data] : parts) {
    zip_source_t* src = zip_source_buffer(za, data.data(), data.size(), 0);
    if (!src || zip_file_add(za, name.c_str(), src, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE) < 0) {
      if (src) zip_source_free(src);
      std::string msg = std::string("cannot add ") + name + " to 3MF package: " + zip_strerror(za);
      zip_discard(za);
      return internal_error(path.string(), msg);
    }
  }
  // zip_close writes everything; the buffers in `parts` must live until here.
  if (zip_close(za) != 0) {
    std::string msg = std::string("cannot write 3MF package: ") + zip_strerror(za);
    zip_discard(za);
    return internal_error(path.string(), msg);
  }
  return Status();
}

}  // namespace

Status write_3mf_objects(const std::vector<Mesh>& meshes, const std::vector<std::string>& names, const fs::path& path) {
  if (meshes.empty()) return bad_input(path.string(), "nothing to write: no objects");
  if (!names.empty() && names.size() != meshes.size())
    return bad_input(path.string(), std::to_string(names.size()) + " names for " + std::to_string(meshes.size()) + " objects");
  std::string model =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<model unit=\"millimeter\" xml:lang=\"en-US\" "
      "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
      " <metadata name=\"Application\">chimera</metadata>\n"
      " <resources>\n";
  for (size_t i = 0; i < meshes.size(); ++i) {
    const std::string label = "object " + std::to_string(i + 1);
    if (meshes[i].num_faces() == 0) return bad_input(path.string(), label + " has no triangles");
    if (auto e = validate_mesh(meshes[i]); !e.empty()) return bad_input(path.string(), label + ": " + e);
    if (meshes[i].V.cwiseAbs().maxCoeff() > 3.0e38) return bad_input(path.string(), label + ": coordinates out of range");
    // 3MF indexes shared vertices and forbids triangles that repeat one.
    Mesh w;
    w.V = meshes[i].V;
    w.F = meshes[i].F;
    weld_vertices(w, 0.0);
    if (w.num_faces() == 0) return bad_input(path.string(), label + " has only degenerate triangles");
    const std::string name = names.empty() || names[i].empty() ? label : names[i];
    append_object(model, w, static_cast<int>(i + 1), name);
  }
  model += " </resources>\n <build>\n";
  for (size_t i = 0; i < meshes.size(); ++i) {
    model += "  <item objectid=\"";
    put(model, static_cast<int>(i + 1));
    model += "\"/>\n";
  }
  model += " </build>\n</model>\n";

  const std::vector<std::pair<std::string, std::string>> parts = {
      {"[Content_Types].xml", kContentTypes}, {"_rels/.rels", kRels}, {"3D/3dmodel.model", std::move(model)}};
  return write_via_temporary(path, [&](const fs::path& tmp) { return write_zip(tmp, path, parts); });
}

Status write_3mf(const RiggedModel& m, const fs::path& path) {
  if (m.mesh.num_faces() == 0) return bad_input(path.string(), "nothing to write: the model has no triangles");
  return write_3mf_objects({m.mesh}, {m.meta.name.empty() ? path.stem().string() : m.meta.name}, path);
}

}  // namespace chimera::io
