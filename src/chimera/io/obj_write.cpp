// SPDX-License-Identifier: GPL-3.0-or-later
// Wavefront OBJ: positions (with vertex colours when present), UVs, normals and per-corner indices,
// plus a .mtl beside it for the materials and their base-colour images.
#include <charconv>
#include <cmath>
#include <fstream>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

// Shortest text that reads back to the same double, independent of the C locale.
void put(std::string& s, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  s.append(buf, r.ptr);
}

void put_row(std::string& s, const char* tag, std::initializer_list<double> xs) {
  s += tag;
  for (double x : xs) {
    s += ' ';
    put(s, x);
  }
  s += '\n';
}

// File names written into the .obj/.mtl must not break their line syntax.
std::string safe_name(std::string n, const std::string& fallback) {
  for (char& c : n)
    if (static_cast<unsigned char>(c) <= ' ' || c == '#' || c == '/' || c == '\\') c = '_';
  return n.empty() ? fallback : n;
}

std::string obj_text(const Mesh& m, const std::string& mtl_name, const std::vector<std::string>& material_names) {
  std::string s;
  s.reserve(static_cast<size_t>(m.num_vertices()) * 40 + static_cast<size_t>(m.num_faces()) * 30);
  s += "# written by chimera\n";
  if (!mtl_name.empty()) s += "mtllib " + mtl_name + "\n";
  const bool colours = m.C.rows() == m.V.rows() && m.C.rows() > 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (colours)
      put_row(s, "v", {m.V(v, 0), m.V(v, 1), m.V(v, 2), m.C(v, 0), m.C(v, 1), m.C(v, 2)});
    else
      put_row(s, "v", {m.V(v, 0), m.V(v, 1), m.V(v, 2)});
  }
  // Our UVs are glTF's (v down); OBJ's v points up.
  for (int t = 0; t < m.TC.rows(); ++t) put_row(s, "vt", {m.TC(t, 0), 1.0 - m.TC(t, 1)});
  for (int n = 0; n < m.N.rows(); ++n) put_row(s, "vn", {m.N(n, 0), m.N(n, 1), m.N(n, 2)});
  const bool uv = m.has_uv(), nrm = m.has_normals();
  int current = -2;
  char buf[16];
  auto idx = [&](int i) {
    const auto r = std::to_chars(buf, buf + sizeof buf, i + 1);
    s.append(buf, r.ptr);
  };
  for (int f = 0; f < m.num_faces(); ++f) {
    const int mat = m.FM.size() ? m.FM[f] : -1;
    if (mat != current && mat >= 0 && mat < static_cast<int>(material_names.size())) {
      s += "usemtl " + material_names[mat] + "\n";
      current = mat;
    }
    s += 'f';
    for (int c = 0; c < 3; ++c) {
      s += ' ';
      idx(m.F(f, c));
      if (uv || nrm) {
        s += '/';
        if (uv) idx(m.FTC(f, c));
        if (nrm) {
          s += '/';
          idx(m.FN(f, c));
        }
      }
    }
    s += '\n';
  }
  return s;
}

}  // namespace

Status write_obj(const RiggedModel& model, const fs::path& path) {
  const Mesh& m = model.mesh;
  if (m.num_faces() == 0) return bad_input(path.string(), "nothing to write: the model has no triangles");
  if (auto e = validate_mesh(m); !e.empty()) return bad_input(path.string(), e);

  // Companion files first, so that a failure leaves no .obj pointing at a missing .mtl.
  const std::string stem = safe_name(path.stem().string(), "model");
  std::vector<fs::path> written;
  auto undo = [&] {
    std::error_code ec;
    for (const auto& p : written) fs::remove(p, ec);
  };
  std::vector<std::string> names;
  std::string mtl_file;
  if (!model.materials.empty() && m.FM.size()) {
    std::string mtl = "# written by chimera\n";
    std::vector<std::string> image_files(model.images.size());
    for (size_t i = 0; i < model.images.size(); ++i) {
      const Image& img = model.images[i];
      const char* ext = img.mime_type == "image/jpeg" ? ".jpg" : ".png";
      image_files[i] = stem + "_" + std::to_string(i) + ext;
    }
    for (size_t k = 0; k < model.materials.size(); ++k) {
      const Material& mat = model.materials[k];
      std::string name = safe_name(mat.name, "material") + "_" + std::to_string(k);
      names.push_back(name);
      mtl += "newmtl " + name + "\n";
      put_row(mtl, "Kd", {mat.base_color[0], mat.base_color[1], mat.base_color[2]});
      put_row(mtl, "d", {mat.base_color[3]});
      if (mat.base_color_image >= 0 && mat.base_color_image < static_cast<int>(model.images.size()))
        mtl += "map_Kd " + image_files[mat.base_color_image] + "\n";
      mtl += "\n";
    }
    for (size_t i = 0; i < model.images.size(); ++i) {
      const auto& b = model.images[i].bytes;
      const fs::path p = path.parent_path() / image_files[i];
      if (Status s = write_file_atomic(p, std::string(b.begin(), b.end())); !s) {
        undo();
        return s;
      }
      written.push_back(p);
    }
    mtl_file = stem + ".mtl";
    const fs::path p = path.parent_path() / mtl_file;
    if (Status s = write_file_atomic(p, mtl); !s) {
      undo();
      return s;
    }
    written.push_back(p);
  }
  Status s = write_file_atomic(path, obj_text(m, mtl_file, names));
  if (!s) undo();
  return s;
}

}  // namespace chimera::io
