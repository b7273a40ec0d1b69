// SPDX-License-Identifier: GPL-3.0-or-later
// Geomview Object File Format (ASCII): OFF, COFF, NOFF, CNOFF and STOFF variants.
//
// Header keyword [ST][C][N]OFF, then "#vertices #faces [#edges]", one vertex per line
// (x y z [nx ny nz] [r g b [a]] [u v]) and one polygon per line (n i1 .. in [face colour]).
// Polygons with more than three corners are fan-triangulated; face colours are ignored.
#include <charconv>
#include <cmath>
#include <string_view>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace {

struct Line {
  int number;  // 1-based, for messages
  std::vector<std::string_view> words;
};

// Non-empty lines with '#' comments removed, split into words.
std::vector<Line> off_lines(std::string_view text) {
  std::vector<Line> out;
  int number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(pos, end - pos);
    ++number;
    pos = end + 1;
    if (auto hash = l.find('#'); hash != std::string_view::npos) l = l.substr(0, hash);
    Line line{number, {}};
    std::size_t i = 0;
    while (i < l.size()) {
      while (i < l.size() && std::isspace(static_cast<unsigned char>(l[i]))) ++i;
      std::size_t j = i;
      while (j < l.size() && !std::isspace(static_cast<unsigned char>(l[j]))) ++j;
      if (j > i) line.words.push_back(l.substr(i, j - i));
      i = j;
    }
    if (!line.words.empty()) out.push_back(std::move(line));
    if (end == text.size()) break;
  }
  return out;
}

std::string at(const Line& l) { return "line " + std::to_string(l.number) + ": "; }

double number(const Line& l, std::string_view w) {
  double v = 0;
  const char* b = w.data();
  if (!w.empty() && w[0] == '+') ++b;  // from_chars rejects a leading '+'
  auto [p, ec] = std::from_chars(b, w.data() + w.size(), v);
  if (ec != std::errc() || p != w.data() + w.size())
    throw InputError(at(l) + "'" + std::string(w) + "' is not a number");
  if (!std::isfinite(v)) throw InputError(at(l) + "non-finite (NaN or Inf) value '" + std::string(w) + "'");
  return v;
}

long integer(const Line& l, std::string_view w, const char* what) {
  long v = 0;
  auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
  if (ec != std::errc() || p != w.data() + w.size())
    throw InputError(at(l) + std::string(what) + " '" + std::string(w) + "' is not an integer");
  return v;
}

struct OffHeader {
  bool texcoords = false, colours = false, normals = false;
};

// Parses the [ST][C][N]OFF keyword; false when the word is not an OFF keyword at all.
bool parse_keyword(std::string_view w, OffHeader& h) {
  if (w.size() < 3 || w.substr(w.size() - 3) != "OFF") return false;
  std::string_view p = w.substr(0, w.size() - 3);
  if (p.rfind("ST", 0) == 0) h.texcoords = true, p.remove_prefix(2);
  if (p.rfind("C", 0) == 0) h.colours = true, p.remove_prefix(1);
  if (p.rfind("N", 0) == 0) h.normals = true, p.remove_prefix(1);
  if (p == "4" || p == "n" || p == "4n")
    throw InputError(std::string(w) + ": OFF with other than 3 dimensions is unsupported");
  if (!p.empty()) throw InputError("unknown OFF header keyword '" + std::string(w) + "'");
  return true;
}

RiggedModel parse_off(std::string_view text) {
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.remove_prefix(3);
  const auto lines = off_lines(text);
  if (lines.empty()) throw InputError("empty OFF file");
  std::size_t li = 0;
  OffHeader h;
  std::vector<std::string_view> counts(lines[0].words.begin(), lines[0].words.end());
  // The keyword is optional in Geomview's format; the counts may follow it on the same line.
  if (parse_keyword(counts[0], h)) {
    counts.erase(counts.begin());
    if (!counts.empty() && counts[0] == "BINARY") throw InputError("binary OFF is unsupported (only ASCII OFF)");
    if (counts.empty()) {
      if (lines.size() < 2) throw InputError("missing vertex and face counts after the OFF header");
      counts.assign(lines[1].words.begin(), lines[1].words.end());
      li = 1;
    }
  }
  const Line& cl = lines[li++];
  if (counts.size() < 2 || counts.size() > 3)
    throw InputError(at(cl) + "expected '#vertices #faces [#edges]', found " + std::to_string(counts.size()) + " values");
  const long nv = integer(cl, counts[0], "vertex count"), nf = integer(cl, counts[1], "face count");
  if (counts.size() == 3) integer(cl, counts[2], "edge count");
  if (nv < 0 || nf < 0) throw InputError(at(cl) + "negative vertex or face count");
  if (nv == 0 || nf == 0) throw InputError("OFF file has no " + std::string(nv == 0 ? "vertices" : "faces"));
  if (static_cast<std::size_t>(nv) > lines.size() - li)
    throw InputError("truncated: header says " + std::to_string(nv) + " vertices, file has " +
                     std::to_string(lines.size() - li) + " lines left");

  RiggedModel m;
  Mesh& mesh = m.mesh;
  mesh.V.resize(nv, 3);
  if (h.normals) mesh.N.resize(nv, 3);
  if (h.texcoords) mesh.TC.resize(nv, 2);
  if (h.colours) mesh.C.setOnes(nv, 4);
  const std::size_t fixed = 3 + (h.normals ? 3 : 0) + (h.texcoords ? 2 : 0);
  bool float_colours = false;
  std::vector<bool> has_alpha(h.colours ? nv : 0);
  for (long v = 0; v < nv; ++v) {
    const Line& l = lines[li++];
    const std::size_t n = l.words.size();
    const std::size_t ncol = n - std::min(n, fixed);
    if (n < fixed || (h.colours ? ncol != 3 && ncol != 4 : ncol != 0))
      throw InputError(at(l) + "vertex " + std::to_string(v) + " has " + std::to_string(n) + " values, expected " +
                       std::to_string(fixed) + (h.colours ? " plus 3 or 4 colour values" : ""));
    std::size_t w = 0;
    for (int c = 0; c < 3; ++c) mesh.V(v, c) = number(l, l.words[w++]);
    if (h.normals) {
      Eigen::Vector3d nrm;
      for (int c = 0; c < 3; ++c) nrm[c] = number(l, l.words[w++]);
      mesh.N.row(v) = nrm.norm() > 0 ? nrm.normalized() : Eigen::Vector3d::UnitZ();
    }
    if (h.colours) has_alpha[v] = ncol == 4;
    for (std::size_t c = 0; c < ncol; ++c) {
      const std::string_view word = l.words[w++];
      float_colours |= word.find_first_of(".eE") != std::string_view::npos;
      mesh.C(v, c) = number(l, word);
    }
    if (h.texcoords)
      for (int c = 0; c < 2; ++c) mesh.TC(v, c) = number(l, l.words[w++]);
  }
  if (h.colours) {
    // Geomview: integer colours are 0..255, floating-point ones 0..1. Alpha defaults to opaque.
    const double top = float_colours ? 1.0 : 255.0;
    for (long v = 0; v < nv; ++v) {
      if (!has_alpha[v]) mesh.C(v, 3) = top;
      if (mesh.C.row(v).minCoeff() < 0 || mesh.C.row(v).maxCoeff() > top * (1 + 1e-6))
        throw InputError("vertex " + std::to_string(v) + " has a colour outside 0.." + (float_colours ? "1" : "255"));
    }
    mesh.C = (mesh.C / top).cwiseMin(1.0);
  }

  if (static_cast<std::size_t>(nf) > lines.size() - li)
    throw InputError("truncated: header says " + std::to_string(nf) + " faces, file has " +
                     std::to_string(lines.size() - li) + " lines left");
  std::vector<Eigen::Vector3i> tris;
  tris.reserve(nf);
  for (long f = 0; f < nf; ++f) {
    const Line& l = lines[li++];
    const long n = integer(l, l.words[0], "corner count");
    if (n < 3) throw InputError(at(l) + "face " + std::to_string(f) + " has " + std::to_string(n) + " corners (need 3 or more)");
    if (n > static_cast<long>(l.words.size()) - 1)  // not words < n + 1: n may be LONG_MAX
      throw InputError(at(l) + "face " + std::to_string(f) + " lists " + std::to_string(l.words.size() - 1) + " of its " +
                       std::to_string(n) + " corners");
    std::vector<int> idx(n);
    for (long k = 0; k < n; ++k) {
      const long i = integer(l, l.words[1 + k], "vertex index");
      if (i < 0 || i >= nv)
        throw InputError(at(l) + "face " + std::to_string(f) + " uses vertex index " + std::to_string(i) +
                         ", out of range (the file has " + std::to_string(nv) + " vertices)");
      idx[k] = static_cast<int>(i);
    }
    for (long k = 1; k + 1 < n; ++k) tris.emplace_back(idx[0], idx[k], idx[k + 1]);
  }
  mesh.F.resize(static_cast<long>(tris.size()), 3);
  for (std::size_t t = 0; t < tris.size(); ++t) mesh.F.row(t) = tris[t].transpose();
  if (h.normals) mesh.FN = mesh.F;
  if (h.texcoords) mesh.FTC = mesh.F;
  return m;
}

}  // namespace

Result<RiggedModel> read_off(const std::filesystem::path& path) {
  return guard(path.string(), [&]() -> RiggedModel {
    auto bytes = read_file_bytes(path);
    if (!bytes) throw InputError(bytes.error().message);
    const auto& b = bytes.value();
    RiggedModel m = parse_off(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
    m.meta.source_file = path.string();
    m.meta.name = path.stem().string();
    return m;
  });
}

}  // namespace chimera::io
