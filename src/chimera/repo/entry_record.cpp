// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/repo/entry_record.hpp"

#include "chimera/ingest/segment_parts.hpp"

namespace chimera::repo {

EntryRecord entry_record(const RiggedModel& m, const EntryProvenance& p) {
  EntryRecord rec;
  rec.name = p.name;
  rec.character_class = to_string(m.meta.character_class);
  rec.source_file = m.meta.source_file;
  rec.source_hash = p.source_hash;
  rec.vertices = m.mesh.num_vertices();
  rec.triangles = m.mesh.num_faces();
  rec.joints = m.skeleton.size();
  rec.clips = static_cast<int>(m.clips.size());
  rec.unit_scale = m.meta.unit_scale;
  rec.ingest_seconds = p.ingest_seconds;
  rec.timings_json = p.timings_json;
  rec.report_json = p.report_json;
  rec.symmetry = m.meta.symmetry;
  for (const Part& part : m.meta.parts) {
    PartRecord pr;
    pr.label = part.label;
    for (int j : part.joints)
      if (j >= 0 && j < m.skeleton.size()) pr.joint_chain.push_back(m.skeleton.joints[j].name);
    for (const auto& loop : part.boundary_loops) pr.loop_sizes.push_back(static_cast<int>(loop.size()));
    pr.area = part_area(m.mesh, part);
    pr.volume = part_volume(m.mesh, part);
    rec.parts.push_back(std::move(pr));
  }
  return rec;
}

}  // namespace chimera::repo
