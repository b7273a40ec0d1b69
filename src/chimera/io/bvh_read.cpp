// SPDX-License-Identifier: GPL-3.0-or-later
// Biovision Hierarchy (BVH) motion files: a joint tree with per-joint channels, then one line of
// channel values per frame. The result is a model with a skeleton, one clip and no mesh.
#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <set>
#include <string_view>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace {

struct Word {
  std::string_view text;
  int line;  // 1-based
};

std::vector<Word> bvh_words(std::string_view s) {
  std::vector<Word> out;
  int line = 1;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') { ++line; ++i; continue; }
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    out.push_back({s.substr(i, j - i), line});
    i = j;
  }
  return out;
}

// Channel kinds: position or rotation about axis 0..2 (x, y, z).
struct Channel {
  bool rotation;
  int axis;
};

struct BvhJoint {
  std::vector<Channel> channels;
  int first_value = 0;  // index of its first channel in a frame line
};

// Real skeletons nest a few dozen levels (CMU mocap: 8); 1000 keeps the recursion a few hundred KB.
constexpr int kMaxDepth = 1000;

class BvhParser {
 public:
  explicit BvhParser(std::string_view text) : w_(bvh_words(text)) {}

  // What was accepted but the user should hear about (after parse).
  const std::vector<std::string>& warnings() const { return warnings_; }

  RiggedModel parse(const std::string& clip_name) {
    expect("HIERARCHY");
    while (peek_is("ROOT")) {
      ++i_;
      parse_joint(-1);
    }
    if (joints_.empty()) fail("expected ROOT after HIERARCHY");
    if (at_end()) throw InputError("missing MOTION section");
    expect("MOTION");
    const long frames = parse_frames();
    const double frame_time = parse_frame_time();
    return build(clip_name, frames, frame_time);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int line = i_ < w_.size() ? w_[i_].line : (w_.empty() ? 1 : w_.back().line);
    throw InputError("line " + std::to_string(line) + ": " + what);
  }
  bool at_end() const { return i_ >= w_.size(); }
  bool peek_is(std::string_view s) const { return !at_end() && w_[i_].text == s; }
  std::string_view next(const char* what) {
    if (at_end()) throw InputError(std::string("unexpected end of file, expected ") + what);
    return w_[i_++].text;
  }
  void expect(std::string_view s) {
    if (at_end()) throw InputError("unexpected end of file, expected " + std::string(s));
    if (w_[i_].text != s) fail("expected '" + std::string(s) + "', found '" + std::string(w_[i_].text) + "'");
    ++i_;
  }
  double number(std::string_view s) const {
    double v = 0;
    const char* b = s.data();
    if (!s.empty() && s[0] == '+') ++b;
    auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) fail("'" + std::string(s) + "' is not a number");
    if (!std::isfinite(v)) fail("non-finite (NaN or Inf) value '" + std::string(s) + "'");
    return v;
  }
  double next_number() {
    if (at_end()) throw InputError("unexpected end of file, expected a number");
    const double v = number(w_[i_].text);
    ++i_;
    return v;
  }
  Eigen::Vector3d offset() {
    expect("OFFSET");
    Eigen::Vector3d o;
    for (int c = 0; c < 3; ++c) o[c] = next_number();
    return o;
  }
  std::string unique_name(std::string name) {
    const std::string base = name;
    for (int k = 2; names_.count(name); ++k) name = base + "." + std::to_string(k);
    names_.insert(name);
    return name;
  }

  // The name is the rest of the line (names may contain spaces); "{" may end that line.
  void parse_joint(int parent, int depth = 0) {
    // One stack frame per level: a file of nested JOINTs must not overflow the stack.
    if (depth >= kMaxDepth) fail("joints nest deeper than " + std::to_string(kMaxDepth) + " levels");
    if (at_end()) throw InputError("unexpected end of file, expected a joint name");
    const int line = w_[i_].line;
    std::string name;
    while (!at_end() && w_[i_].line == line && w_[i_].text != "{") {
      if (!name.empty()) name += ' ';
      name += w_[i_++].text;
    }
    if (name.empty()) fail("joint without a name");
    if (names_.count(name)) fail("duplicate joint name '" + name + "'");
    names_.insert(name);
    expect("{");
    const int self = static_cast<int>(joints_.size());
    Joint j;
    j.name = name;
    j.parent = parent;
    skeleton_.joints.push_back(j);
    joints_.emplace_back();
    skeleton_.joints[self].rest.t = offset();
    if (peek_is("CHANNELS")) {
      ++i_;
      const double n = next_number();
      if (n < 0 || n > 6 || n != std::floor(n)) fail("CHANNELS count must be 0 to 6");
      joints_[self].first_value = num_values_;
      std::set<std::pair<bool, int>> seen;
      for (int k = 0; k < static_cast<int>(n); ++k) {
        const Channel c = channel(next("a channel name"));
        if (!seen.insert({c.rotation, c.axis}).second) fail("duplicate channel in joint '" + name + "'");
        joints_[self].channels.push_back(c);
      }
      num_values_ += static_cast<int>(n);
    }
    while (true) {
      if (peek_is("}")) {
        ++i_;
        return;
      }
      if (peek_is("JOINT")) {
        ++i_;
        parse_joint(self, depth + 1);
      } else if (peek_is("End")) {
        ++i_;
        expect("Site");
        expect("{");
        Joint e;
        e.name = unique_name(name + "_End");
        e.parent = self;
        e.rest.t = offset();
        expect("}");
        skeleton_.joints.push_back(std::move(e));
        joints_.emplace_back();
      } else {
        if (at_end()) throw InputError("unexpected end of file inside joint '" + name + "'");
        fail("unexpected '" + std::string(w_[i_].text) + "' in joint '" + name + "'");
      }
    }
  }

  Channel channel(std::string_view s) const {
    std::string l(s);
    for (auto& ch : l) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (l.size() == 9 && l.substr(1) == "position" && l[0] >= 'x' && l[0] <= 'z') return {false, l[0] - 'x'};
    if (l.size() == 9 && l.substr(1) == "rotation" && l[0] >= 'x' && l[0] <= 'z') return {true, l[0] - 'x'};
    fail("unknown channel '" + std::string(s) + "'");
  }

  long parse_frames() {
    // "Frames: N", tolerating "Frames : N" and "Frames:N".
    std::string_view w = next("Frames:");
    if (w.rfind("Frames", 0) != 0) fail("expected 'Frames:'");
    std::string_view rest = w.substr(6);
    if (rest.empty()) rest = next("':'");
    if (rest.rfind(":", 0) == 0) rest.remove_prefix(1);
    if (rest.empty()) rest = next("the frame count");
    long n = 0;
    auto [p, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), n);
    if (ec != std::errc() || p != rest.data() + rest.size()) fail("frame count '" + std::string(rest) + "' is not an integer");
    if (n < 0) fail("negative frame count");
    return n;
  }

  double parse_frame_time() {
    expect("Frame");
    std::string_view w = next("Time:");
    if (w.rfind("Time", 0) != 0) fail("expected 'Frame Time:'");
    std::string_view rest = w.substr(4);
    if (rest.empty()) rest = next("':'");
    if (rest.rfind(":", 0) == 0) rest.remove_prefix(1);
    if (rest.empty()) rest = next("the frame time");
    const double t = number(rest);
    if (!(t > 0)) fail("frame time must be positive, not " + std::string(rest));
    return t;
  }

  // Rotation of one joint's channels, composed in the listed order: R = R_c1 * R_c2 * R_c3.
  static Eigen::Quaterniond channel_rotation(const BvhJoint& j, const double* values) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (std::size_t k = 0; k < j.channels.size(); ++k)
      if (j.channels[k].rotation)
        q = q * Eigen::AngleAxisd(values[k] * M_PI / 180.0, Eigen::Vector3d::Unit(j.channels[k].axis));
    return q.normalized();
  }

  // One frame line's values as keys at time t.
  void add_frame(Clip& clip, const std::vector<int>& channel_of, const std::vector<double>& values, double t) const {
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      if (channel_of[j] < 0) continue;
      const BvhJoint& bj = joints_[j];
      JointAnimation& a = clip.channels[channel_of[j]];
      const double* v = values.data() + bj.first_value;
      bool rot = false, pos = false;
      Eigen::Vector3d tr = skeleton_.joints[j].rest.t;
      for (std::size_t k = 0; k < bj.channels.size(); ++k) {
        if (bj.channels[k].rotation) rot = true;
        else pos = true, tr[bj.channels[k].axis] = v[k];  // absolute local position
      }
      if (rot) {
        Eigen::Quaterniond q = channel_rotation(bj, v);
        if (!a.rotation.values.empty() && q.dot(a.rotation.values.back()) < 0) q.coeffs() *= -1;
        a.rotation.times.push_back(t);
        a.rotation.values.push_back(q);
      }
      if (pos) {
        a.translation.times.push_back(t);
        a.translation.values.push_back(tr);
      }
    }
  }

  RiggedModel build(const std::string& clip_name, long frames, double frame_time) {
    RiggedModel m;
    m.skeleton = skeleton_;
    rebind_to_rest(m.skeleton);
    Clip clip;
    clip.name = clip_name;
    std::vector<int> channel_of(joints_.size(), -1);
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      bool rot = false, pos = false;
      for (const auto& c : joints_[j].channels) (c.rotation ? rot : pos) = true;
      if (!rot && !pos) continue;
      JointAnimation a;
      a.joint = static_cast<int>(j);
      channel_of[j] = static_cast<int>(clip.channels.size());
      clip.channels.push_back(std::move(a));
    }
    if (num_values_ == 0) throw InputError("BVH hierarchy has no channels");

    // Frame lines: the words after "Frame Time: t", grouped by their line number. All complete
    // lines are read whatever `Frames:` says (exporters often get it wrong), with a warning; a
    // short last line is dropped only when the count says the file was cut before its end.
    std::vector<double> values(num_values_);
    long f = 0;
    for (; !at_end(); ++f) {
      const int line = w_[i_].line;
      int n = 0;
      for (; !at_end() && w_[i_].line == line; ++n, ++i_)
        if (n < num_values_) values[n] = number(w_[i_].text);
      if (n != num_values_) {
        if (n < num_values_ && at_end() && f < frames && f > 0) {
          warnings_.push_back("'Frames: " + std::to_string(frames) + "' but the file ends inside frame " + std::to_string(f + 1) +
                              " (line " + std::to_string(line) + "); using the " + std::to_string(f) + " complete frames");
          break;
        }
        throw InputError("line " + std::to_string(line) + ": frame " + std::to_string(f) + " has " + std::to_string(n) +
                         " values, expected " + std::to_string(num_values_) + " (the CHANNELS declared)");
      }
      add_frame(clip, channel_of, values, f * frame_time);
    }
    if (f == 0) throw InputError("MOTION has no frames");
    if (warnings_.empty() && f != frames)
      warnings_.push_back("'Frames: " + std::to_string(frames) + "' but " + std::to_string(f) + " frame lines follow; using the " +
                          std::to_string(f));
    m.clips.push_back(std::move(clip));
    return m;
  }

  std::vector<Word> w_;
  std::size_t i_ = 0;
  Skeleton skeleton_;
  std::vector<BvhJoint> joints_;  // parallel to skeleton_.joints (End Sites have no channels)
  std::set<std::string> names_;
  int num_values_ = 0;
  std::vector<std::string> warnings_;
};

}  // namespace

Result<RiggedModel> read_bvh(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  return guard(path.string(), [&]() -> RiggedModel {
    auto bytes = read_file_bytes(path);
    if (!bytes) throw InputError(bytes.error().message);
    const auto& b = bytes.value();
    std::string_view text(reinterpret_cast<const char*>(b.data()), b.size());
    if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.remove_prefix(3);
    BvhParser parser(text);
    RiggedModel m = parser.parse(path.stem().string());
    if (warnings) warnings->insert(warnings->end(), parser.warnings().begin(), parser.warnings().end());
    m.meta.source_file = path.string();
    m.meta.name = path.stem().string();
    return m;
  });
}

}  // namespace chimera::io
