// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/save.hpp"

#include "chimera/core/file.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/similarity.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

const char* supported_output_formats() { return "glb, gltf, obj, stl, 3mf"; }

Status save_model(const RiggedModel& model, const fs::path& path, const SaveOptions& opts) {
  const std::string ext = lower_extension(path);
  const bool print_format = ext == "stl" || ext == "3mf";
  if (ext != "glb" && ext != "gltf" && ext != "obj" && !print_format)
    return bad_input(path.string(), "unknown output format '." + ext + "' (supported: " +
                                        supported_output_formats() + ")");
  if (model.mesh.F.rows() == 0) return bad_input(path.string(), "nothing to write: the model has no triangles");
  if (opts.units == Units::Millimetres && opts.height_mm < 0)
    return bad_input(path.string(), "height in mm must be positive");

  RiggedModel m = model;
  if (opts.units == Units::Millimetres) {
    const Box box = bounding_box(m.mesh.V);
    const double height = box.size().y();
    double scale = 1000.0 * m.meta.metres_per_unit;
    if (opts.height_mm > 0) {
      if (height <= 0) return bad_input(path.string(), "the model has no height to scale to " +
                                                           std::to_string(opts.height_mm) + " mm");
      scale = opts.height_mm / height;
    }
    transform_model(m, scale, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    m.meta.metres_per_unit = 0.001;
  }
  if (print_format) {
    // Slicers and 3MF are +Z up: rotate +Y up to +Z up, and rest the part on z = 0.
    Eigen::Matrix3d R;
    R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    transform_model(m, 1.0, R, Eigen::Vector3d::Zero());
    const Box box = bounding_box(m.mesh.V);
    transform_model(m, 1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -box.min.z()));
  }
  if (ext == "glb" || ext == "gltf") return write_glb(m, path, opts.max_influences, ext == "glb", opts.entry_record);
  if (ext == "obj") return write_obj(m, path);
  if (ext == "stl") return write_stl(m, path);
  return write_3mf(m, path);
}

}  // namespace chimera::io
