// SPDX-License-Identifier: GPL-3.0-or-later
// Surface merging on the bundled characters: cut a disc-shaped piece off a closed model, move it
// away along its loop normal and merge it back. The result must be closed and free of
// self-intersections again, with the model's genus.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/merge/surface_merge.hpp"

using namespace chimera;

namespace {

// Plain triangle OFF, enough for the CGAL sample meshes (the project reader is tested elsewhere).
Mesh read_off_triangles(const std::string& path) {
  std::ifstream in(path);
  std::string magic;
  in >> magic;
  int nv = 0, nf = 0, ne = 0;
  in >> nv >> nf >> ne;
  Mesh m;
  m.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v) in >> m.V(v, 0) >> m.V(v, 1) >> m.V(v, 2);
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    int k = 0;
    in >> k >> m.F(f, 0) >> m.F(f, 1) >> m.F(f, 2);
  }
  if (!in) m = Mesh{};
  return m;
}

// The faces reachable from `seed` by crossing at most `rings` edges, as their own mesh; the
// rest as another. Vertices are renumbered per side.
struct Cut {
  Mesh main, part;
};
Mesh sub_mesh(const Mesh& m, const std::vector<int>& faces) {
  std::vector<int> map(m.num_vertices(), -1);
  Mesh s;
  int n = 0;
  for (int f : faces)
    for (int k = 0; k < 3; ++k)
      if (map[m.F(f, k)] < 0) map[m.F(f, k)] = n++;
  s.V.resize(n, 3);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (map[v] >= 0) s.V.row(map[v]) = m.V.row(v);
  s.F.resize(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) s.F(i, k) = map[m.F(faces[i], k)];
  return s;
}
Cut cut_disc(const Mesh& m, int seed_face, int rings) {
  std::vector<std::vector<int>> vf(m.num_vertices());
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) vf[m.F(f, k)].push_back(f);
  std::vector<int> depth(m.num_faces(), -1), order{seed_face};
  depth[seed_face] = 0;
  for (size_t h = 0; h < order.size(); ++h) {
    const int f = order[h];
    if (depth[f] >= rings) continue;
    for (int k = 0; k < 3; ++k)
      for (int g : vf[m.F(f, k)])
        if (depth[g] < 0) {
          depth[g] = depth[f] + 1;
          order.push_back(g);
        }
  }
  std::vector<int> in, out;
  for (int f = 0; f < m.num_faces(); ++f) (depth[f] >= 0 ? in : out).push_back(f);
  return {sub_mesh(m, out), sub_mesh(m, in)};
}

void cut_and_remerge(const char* file, int axis, int rings) {
  const Mesh m = read_off_triangles(std::string(CHIMERA_DATA_DIR) + "/" + file);
  ASSERT_GT(m.num_faces(), 0) << file;
  const TopologyReport before = analyze_topology(m.F, m.num_vertices());
  ASSERT_TRUE(before.closed());
  int seed = 0;  // the face furthest along +axis: a limb tip or the head
  for (int f = 1; f < m.num_faces(); ++f)
    if (m.V(m.F(f, 0), axis) > m.V(m.F(seed, 0), axis)) seed = f;
  const Cut cut = cut_disc(m, seed, rings);
  const auto main_loops = boundary_loops(cut.main.F, cut.main.num_vertices());
  const auto part_loops = boundary_loops(cut.part.F, cut.part.num_vertices());
  ASSERT_EQ(main_loops.size(), 1u);
  ASSERT_EQ(part_loops.size(), 1u);

  SurfaceMergeOptions opts;
  opts.gap = 1.0;
  auto r = surface_merge(cut.main, main_loops[0], cut.part, part_loops[0], opts);
  ASSERT_TRUE(r.ok()) << file << ": " << r.error().what();
  const TopologyReport after = analyze_topology(r->mesh.F, r->mesh.num_vertices());
  EXPECT_TRUE(after.closed()) << file;
  EXPECT_TRUE(after.manifold()) << file;
  EXPECT_TRUE(after.oriented()) << file;
  EXPECT_EQ(after.components, 1) << file;
  EXPECT_EQ(after.genus, before.genus) << file;
  EXPECT_GT(r->part_shift.norm(), 0.0);
  // The inputs themselves may touch elsewhere; only what the merge made is ours to check.
  const auto pairs = self_intersecting_faces(r->mesh.V, r->mesh.F);
  const int first_seam = cut.main.num_faces() + cut.part.num_faces();
  for (auto [a, b] : pairs) EXPECT_TRUE(a < first_seam && b < first_seam) << file << ": seam face in " << a << "," << b;
  auto z = naive_zip(cut.main, main_loops[0], cut.part, part_loops[0], opts);
  ASSERT_TRUE(z.ok());
  std::printf("[ seam     ] %-12s loops %zu/%zu: optimal min angle %.2f deg, mean E_r %.3f | naive zip %.2f deg, "
              "mean E_r %.3f\n",
              file, main_loops[0].size(), part_loops[0].size(), r->quality.min_angle_deg, r->quality.mean_regularity,
              z->quality.min_angle_deg, z->quality.mean_regularity);
  EXPECT_GT(r->quality.min_angle_deg, z->quality.min_angle_deg) << file;
}

}  // namespace

TEST(SurfaceMergeData, CamelPieceCutAndMergedBack) { cut_and_remerge("camel/camel.off", 1, 6); }
TEST(SurfaceMergeData, ElephantPieceCutAndMergedBack) { cut_and_remerge("elephant/elephant.off", 0, 4); }
