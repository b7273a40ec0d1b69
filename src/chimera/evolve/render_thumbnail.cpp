// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/render_thumbnail.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <png.h>

#include <cmath>
#include <mutex>

#include "chimera/core/geometry.hpp"
#include "chimera/evolve/shape_descriptor.hpp"
#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

namespace {

// OSMesa keeps one current context per thread, but its state tracker is not meant to be driven
// from several threads at once; renders are serialized.
std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

Eigen::Vector3f family_colour(const std::string& label) {
  static const float palette[][3] = {{0.80f, 0.62f, 0.45f}, {0.85f, 0.70f, 0.52f}, {0.55f, 0.70f, 0.85f},
                                     {0.90f, 0.55f, 0.50f}, {0.60f, 0.80f, 0.55f}, {0.85f, 0.80f, 0.45f},
                                     {0.65f, 0.55f, 0.85f}, {0.50f, 0.75f, 0.75f}, {0.80f, 0.55f, 0.75f},
                                     {0.55f, 0.60f, 0.95f}, {0.70f, 0.70f, 0.70f}};
  const std::string f = label_family(label);
  size_t k = kCompositionFamilies.size() - 1;
  for (size_t i = 0; i + 1 < kCompositionFamilies.size(); ++i)
    if (f == kCompositionFamilies[i]) k = i;
  return {palette[k][0], palette[k][1], palette[k][2]};
}

void write_to_vector(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

}  // namespace

Result<std::vector<std::uint8_t>> render_rgb(const RiggedModel& m, const ThumbnailOptions& opts) {
  const int w = opts.width, h = opts.height;
  if (w <= 0 || h <= 0) return bad_input("", "thumbnail size must be positive");
  std::lock_guard<std::mutex> lock(render_mutex());
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) return internal_error("", "cannot create an OSMesa context");
  std::vector<std::uint8_t> rgba(static_cast<size_t>(w) * h * 4);
  if (!OSMesaMakeCurrent(ctx, rgba.data(), GL_UNSIGNED_BYTE, w, h)) {
    OSMesaDestroyContext(ctx);
    return internal_error("", "cannot make the OSMesa context current");
  }
  // Face colours by part.
  std::vector<Eigen::Vector3f> colour(m.mesh.num_faces(), Eigen::Vector3f(0.75f, 0.75f, 0.75f));
  for (const Part& p : m.meta.parts)
    for (int f : p.faces)
      if (f >= 0 && f < m.mesh.num_faces()) colour[f] = family_colour(p.label);

  // View rotation: yaw about +Y, then pitch about +X (camera looks down -Z of eye space).
  const double yaw = opts.yaw_deg * M_PI / 180, pitch = opts.pitch_deg * M_PI / 180;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  MatrixX3d P = m.mesh.V * R.transpose();
  Eigen::Vector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  const double half = 0.55 * std::max((hi - lo).x() * h / double(w), (hi - lo).y());
  const double aspect = double(w) / h;

  glViewport(0, 0, w, h);
  glClearColor(opts.background[0] / 255.f, opts.background[1] / 255.f, opts.background[2] / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  const double depth = (hi - lo).z() + 1.0;
  glOrtho(mid.x() - half * aspect, mid.x() + half * aspect, mid.y() - half, mid.y() + half, -(mid.z() + depth),
          -(mid.z() - depth));
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glShadeModel(GL_FLAT);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_LIGHT1);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_NORMALIZE);
  const GLfloat key_dir[] = {0.3f, 0.5f, 1.0f, 0.0f}, key[] = {0.75f, 0.75f, 0.75f, 1.f};
  const GLfloat fill_dir[] = {-0.6f, 0.2f, 0.4f, 0.0f}, fill[] = {0.25f, 0.25f, 0.28f, 1.f};
  const GLfloat ambient[] = {0.2f, 0.2f, 0.2f, 1.f}, none[] = {0, 0, 0, 1};
  glLightfv(GL_LIGHT0, GL_POSITION, key_dir);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, key);
  glLightfv(GL_LIGHT0, GL_SPECULAR, none);
  glLightfv(GL_LIGHT1, GL_POSITION, fill_dir);
  glLightfv(GL_LIGHT1, GL_DIFFUSE, fill);
  glLightfv(GL_LIGHT1, GL_SPECULAR, none);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  const MatrixX3d N = face_normals(P, m.mesh.F);
  glBegin(GL_TRIANGLES);
  for (int f = 0; f < m.mesh.num_faces(); ++f) {
    glColor3f(colour[f].x(), colour[f].y(), colour[f].z());
    glNormal3d(N(f, 0), N(f, 1), N(f, 2));
    for (int k = 0; k < 3; ++k) {
      const int v = m.mesh.F(f, k);
      glVertex3d(P(v, 0), P(v, 1), P(v, 2));
    }
  }
  glEnd();
  glFinish();
  OSMesaDestroyContext(ctx);

  std::vector<std::uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) rgb[(static_cast<size_t>(y) * w + x) * 3 + c] = rgba[(static_cast<size_t>(h - 1 - y) * w + x) * 4 + c];
  return rgb;
}

Result<std::vector<std::uint8_t>> encode_png(const std::vector<std::uint8_t>& rgb, int width, int height) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(width) * height * 3)
    return bad_input("", "pixel buffer does not match the image size");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return internal_error("", "libpng: cannot create a writer");
  png_infop info = png_create_info_struct(png);
  std::vector<std::uint8_t> out;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return internal_error("", "libpng failed to encode the thumbnail");
  }
  png_set_write_fn(png, &out, write_to_vector, nullptr);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb.data() + static_cast<size_t>(y) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

Result<std::vector<std::uint8_t>> render_thumbnail(const RiggedModel& m, const ThumbnailOptions& opts) {
  auto rgb = render_rgb(m, opts);
  if (!rgb) return rgb.error();
  return encode_png(*rgb, opts.width, opts.height);
}

}  // namespace chimera
