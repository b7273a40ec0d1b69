// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/mesh.hpp"

#include <cmath>
#include <sstream>

#include "chimera/core/geometry.hpp"

namespace chimera {

namespace {
template <class M>
bool all_finite(const M& m) {
  return m.size() == 0 || m.allFinite();
}
template <class M>
std::string check_index_table(const char* name, const M& idx, long rows, long limit) {
  if (idx.rows() == 0 && limit == 0) return "";
  if (idx.rows() != rows) {
    std::ostringstream s;
    s << name << " has " << idx.rows() << " rows for " << rows << " faces";
    return s.str();
  }
  if (idx.size() && (idx.minCoeff() < 0 || idx.maxCoeff() >= limit)) {
    std::ostringstream s;
    s << name << " index out of range (" << idx.minCoeff() << ".." << idx.maxCoeff() << " for " << limit
      << " entries)";
    return s.str();
  }
  return "";
}
}  // namespace

std::string validate_mesh(const Mesh& m) {
  if (m.V.rows() == 0 || m.F.rows() == 0) return "empty mesh (no vertices or no triangles)";
  if (!all_finite(m.V)) return "non-finite (NaN or Inf) vertex coordinates";
  if (auto e = check_index_table("face", m.F, m.F.rows(), m.V.rows()); !e.empty()) return e;
  if (m.has_uv()) {
    if (!all_finite(m.TC)) return "non-finite texture coordinates";
    if (auto e = check_index_table("UV corner", m.FTC, m.F.rows(), m.TC.rows()); !e.empty()) return e;
  }
  if (m.has_normals()) {
    if (!all_finite(m.N)) return "non-finite normals";
    if (auto e = check_index_table("normal corner", m.FN, m.F.rows(), m.N.rows()); !e.empty()) return e;
  }
  if (m.C.rows() && m.C.rows() != m.V.rows()) return "vertex colour count differs from vertex count";
  if (m.FM.size() && m.FM.size() != m.F.rows()) return "face material count differs from face count";
  return "";
}

void append_mesh(Mesh& a, const Mesh& b) {
  const int nv = a.num_vertices(), nf = a.num_faces();
  const bool uv = a.has_uv() || b.has_uv();
  const bool nrm = a.has_normals() || b.has_normals();
  const bool col = a.C.rows() || b.C.rows();
  const bool mat = a.FM.size() || b.FM.size();

  // Gives a mesh lacking an attribute a default table so that both sides can be concatenated.
  auto fill = [](Mesh& m, bool uv, bool nrm, bool col, bool mat) {
    if (uv && !m.has_uv()) {
      m.TC = MatrixX2d::Zero(1, 2);
      m.FTC = MatrixX3i::Zero(m.F.rows(), 3);
    }
    if (nrm && !m.has_normals()) {
      m.N = vertex_normals(m.V, m.F);
      m.FN = m.F;
    }
    if (col && !m.C.rows()) m.C = MatrixX4d::Ones(m.V.rows(), 4);
    if (mat && !m.FM.size()) m.FM = Eigen::VectorXi::Zero(m.F.rows());
  };
  Mesh bb = b;
  fill(a, uv, nrm, col, mat);
  fill(bb, uv, nrm, col, mat);

  auto stack = [](auto& top, const auto& bottom, int offset) {
    using M = std::decay_t<decltype(top)>;
    M out(top.rows() + bottom.rows(), top.cols());
    out << top, (bottom.array() + offset).matrix();
    top = out;
  };
  auto stack_rows = [](auto& top, const auto& bottom) {
    using M = std::decay_t<decltype(top)>;
    M out(top.rows() + bottom.rows(), top.cols());
    out << top, bottom;
    top = out;
  };
  const int ntc = static_cast<int>(a.TC.rows()), nn = static_cast<int>(a.N.rows());
  stack_rows(a.V, bb.V);
  stack(a.F, bb.F, nv);
  if (uv) {
    stack_rows(a.TC, bb.TC);
    stack(a.FTC, bb.FTC, ntc);
  }
  if (nrm) {
    stack_rows(a.N, bb.N);
    stack(a.FN, bb.FN, nn);
  }
  if (col) stack_rows(a.C, bb.C);
  if (mat) {
    Eigen::VectorXi fm(nf + bb.F.rows());
    fm << a.FM, bb.FM;
    a.FM = fm;
  }
}

}  // namespace chimera
