// SPDX-License-Identifier: GPL-3.0-or-later
// The `chimera` program as a user meets it: exit codes, the one-line error contract, no partial
// output on bad input, and what `inspect --json` reports on every bundled character.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include "chimera/core/animation.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/skinning.hpp"
#include "chimera/io/load.hpp"
#include "process.hpp"

using chimera::test::describe;
using chimera::test::chimera_run;
using chimera::test::run;
using chimera::test::RunResult;
using chimera::test::ScratchDir;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path kData = CHIMERA_DATA_DIR;
const fs::path kBad = fs::path(CHIMERA_TEST_DIR) / "data" / "bad";
const std::string kExe = CHIMERA_EXE;

std::string cmdline(std::vector<std::string> args) {
  args.insert(args.begin(), "chimera");
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The error contract: exit 2, stdout silent, exactly one stderr line "chimera: error: ...".
// With `file`, the line must be "chimera: error: FILE: message".
void expect_bad_input(const std::vector<std::string>& args, const std::string& file = "") {
  const RunResult r = chimera_run(args);
  const std::string what = describe(args, r);
  EXPECT_EQ(r.exit_code, 2) << what;
  EXPECT_EQ(r.out, "") << what;
  const auto lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << what;
  const std::string prefix = "chimera: error: " + file + (file.empty() ? "" : ": ");
  EXPECT_EQ(lines[0].rfind(prefix, 0), 0u) << "expected the line to start with '" << prefix << "'\n" << what;
  EXPECT_GT(lines[0].size(), prefix.size() + 5) << "the message says nothing\n" << what;
}

json inspect_json(const fs::path& file, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"inspect", file.string(), "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const RunResult r = chimera_run(args);
  if (r.exit_code != 0) {
    ADD_FAILURE() << describe(args, r);
    return json::object();
  }
  try {
    return json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "inspect --json printed no JSON: " << e.what() << "\n" << describe(args, r);
    return json::object();
  }
}

// ---------------------------------------------------------------------------------------------
// The bad-input corpus (tests/data/bad, written by make_corpus.py).

std::vector<fs::path> corpus_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kBad)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name == "README.txt" || name == "make_corpus.py" || name[0] == '.') continue;
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// What a clear message for each corpus file mentions (any one of the words, case-insensitive).
const std::map<std::string, std::vector<std::string>> kCorpus = {
    {"truncated.glb", {"truncat", "short", "end", "length", "size", "chunk"}},
    {"wrong_magic.glb", {"magic", "not a glb", "not a gltf", "glTF"}},
    {"index_out_of_range.glb", {"index", "range"}},
    {"nan_position.glb", {"nan", "finite"}},
    {"inf_position.glb", {"inf", "finite"}},
    {"joint_out_of_range.glb", {"joint"}},
    {"weights_sum_half.glb", {"weight"}},
    {"missing_bin.gltf", {"missing_buffer.bin", "buffer"}},
    {"no_faces.off", {"empty", "no triangles", "no faces", "0 faces"}},
    {"nan.off", {"nan", "finite", "number"}},
    {"inf.off", {"inf", "finite", "number"}},
    {"index_out_of_range.off", {"index", "range"}},
    {"truncated.iqm", {"truncat", "short", "end", "size", "beyond", "outside", "range"}},
    {"wrong_values_per_frame.bvh", {"frame", "values", "channels"}},
    {"frame_time_zero.bvh", {"frame time"}},
    {"frame_time_negative.bvh", {"frame time"}},
    {"too_few_values.bvh", {"values", "channels"}},
    {"text_named.glb", {"magic", "not a glb", "not a gltf", "glTF"}},
    {"png_named.obj", {"obj", "not a model", "no triangles", "empty", "parse", "read", "import"}},
    {"empty.glb", {"empty"}},
};

TEST(BadInputCorpus, HoldsEveryCaseOfTheReadme) {
  std::set<std::string> present;
  for (const auto& f : corpus_files()) present.insert(f.filename().string());
  for (const auto& [name, words] : kCorpus)
    EXPECT_TRUE(present.count(name)) << name << " is missing: run python3 tests/data/bad/make_corpus.py";
  for (const auto& name : present)
    EXPECT_TRUE(kCorpus.count(name)) << name << " is in the corpus but not in this test's table";
  EXPECT_TRUE(fs::exists(kBad / "README.txt"));
}

class BadInput : public ::testing::TestWithParam<fs::path> {};

TEST_P(BadInput, InspectFailsWithOneLineNamingTheFile) {
  const fs::path file = GetParam();
  expect_bad_input({"inspect", file.string()}, file.string());
  expect_bad_input({"inspect", file.string(), "--json"}, file.string());
}

TEST_P(BadInput, MessageSaysWhatIsWrong) {
  const fs::path file = GetParam();
  const auto it = kCorpus.find(file.filename().string());
  ASSERT_NE(it, kCorpus.end()) << "the corpus file " << file << " has no expected words in kCorpus";
  const RunResult r = chimera_run({"inspect", file.string()});
  // Only the message counts, not the file name before it (which often holds the very word).
  const std::string head = "chimera: error: " + file.string() + ": ";
  ASSERT_EQ(r.err.rfind(head, 0), 0u) << r.err;
  const std::string msg = lower(r.err.substr(head.size()));
  const bool says = std::any_of(it->second.begin(), it->second.end(),
                                [&](const std::string& w) { return msg.find(lower(w)) != std::string::npos; });
  EXPECT_TRUE(says) << "message for " << file.filename() << " mentions none of the expected words: " << r.err;
}

TEST_P(BadInput, ConvertFailsAndLeavesNoOutput) {
  const fs::path file = GetParam();
  ScratchDir out;
  ASSERT_FALSE(out.path().empty());
  for (const char* name : {"out.glb", "out.stl", "out.gltf", "out.obj", "out.3mf"}) {
    expect_bad_input({"convert", file.string(), (out / name).string()}, file.string());
    EXPECT_TRUE(out.entries().empty()) << "convert " << file << " " << name << " left files in the output folder";
  }
  expect_bad_input({"convert", file.string(), (out / "mm.stl").string(), "--units", "mm", "--height-mm", "120"},
                   file.string());
  EXPECT_TRUE(out.entries().empty());
}

TEST_P(BadInput, ConvertDoesNotTouchAnExistingOutput) {
  const fs::path file = GetParam();
  ScratchDir out;
  const fs::path target = out / "out.glb";
  { std::ofstream(target) << "previous content"; }
  expect_bad_input({"convert", file.string(), target.string()}, file.string());
  EXPECT_EQ(chimera::test::read_text(target), "previous content");
  EXPECT_EQ(out.entries().size(), 1u) << "a temporary file was left behind";
}

std::string param_name(const ::testing::TestParamInfo<fs::path>& info) {
  std::string n = info.param.filename().string();
  for (auto& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(corpus_files()), param_name);

// Exported captures often get `Frames:` wrong: they load with the frame lines present and one
// warning line; a root without position channels is an in-place capture.
TEST(BadInputCorpus, BvhFrameCountMismatchLoadsWithOneWarning) {
  const fs::path ok = kBad / "accepted";
  for (const char* name : {"frames_count_too_high.bvh", "frames_count_too_low.bvh", "in_place_root.bvh"}) {
    SCOPED_TRACE(name);
    const fs::path file = ok / name;
    const RunResult r = chimera_run({"inspect", file.string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << describe({"inspect", file.string()}, r);
    const json j = json::parse(r.out);
    ASSERT_EQ(j["clips"].size(), 1u);
    // Three frame lines at 1/30 s: 2/30 s long, whatever the count said.
    EXPECT_NEAR(j["clips"][0]["duration"].get<double>(), 2 * 0.0333333, 1e-6);
    const auto lines = r.err_lines();
    if (std::string(name) == "in_place_root.bvh") {
      EXPECT_TRUE(lines.empty()) << r.err;
      continue;
    }
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("chimera: warning: " + file.string() + ": 'Frames: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find("3"), std::string::npos) << lines[0];
    ASSERT_EQ(j["warnings"].size(), 1u);
  }
}

// The files the corruptions start from load: so each corpus file fails for its own defect.
TEST(BadInputCorpus, UncorruptedOriginalsLoad) {
  const fs::path ok = kBad / "accepted";
  for (const char* name : {"skinned_tetrahedron.glb", "tetrahedron.off", "tetrahedron.iqm", "two_joints.bvh"}) {
    SCOPED_TRACE(name);
    const json j = inspect_json(ok / name);
    if (j.empty()) continue;
    if (std::string(name) == "two_joints.bvh") {
      EXPECT_EQ(j["triangles"], 0);
      EXPECT_EQ(j["joints"], 3);  // Hips, Spine and the End Site as a leaf joint
      ASSERT_EQ(j["clips"].size(), 1u);
      EXPECT_NEAR(j["clips"][0]["duration"].get<double>(), 2 * 0.0333333, 1e-6);
      continue;
    }
    EXPECT_EQ(j["vertices"], 4);
    EXPECT_EQ(j["triangles"], 4);
    EXPECT_EQ(j["closed"], true);
    EXPECT_EQ(j["genus"], 0);
    EXPECT_GT(j["volume"].get<double>(), 0);
  }
  const json g = inspect_json(ok / "skinned_tetrahedron.glb");
  if (!g.empty()) {
    EXPECT_EQ(g["joints"], 2);
    ASSERT_EQ(g["clips"].size(), 1u);
    EXPECT_EQ(g["clips"][0]["name"], "Bend");
    EXPECT_NEAR(g["clips"][0]["duration"].get<double>(), 1.0, 1e-6);
  }
  ScratchDir out;
  const RunResult r = chimera_run({"convert", (ok / "skinned_tetrahedron.glb").string(), (out / "t.glb").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "t.glb"));
}

// Inspect describes a non-manifold mesh instead of rejecting it; later stages decide.
TEST(Inspect, ReportsNonManifoldEdgesWithoutFailing) {
  const json j = inspect_json(kBad / "accepted" / "nonmanifold_fin.off");
  if (j.empty()) return;
  EXPECT_GT(j["nonmanifold_edges"].get<int>(), 0);
  EXPECT_EQ(j["nonmanifold_edges"], 1);
  EXPECT_EQ(j["manifold"], false);
  EXPECT_EQ(j["closed"], false);
  EXPECT_TRUE(j["genus"].is_null());
  EXPECT_TRUE(j["volume"].is_null());
}

// ---------------------------------------------------------------------------------------------
// Usage errors and help.

TEST(Usage, MistakesExitTwoWithOneLine) {
  const std::string fox = (kData / "fox" / "Fox.glb").string();
  ScratchDir out;
  const std::vector<std::vector<std::string>> cases = {
      {},
      {"frobnicate"},
      {"inspect"},
      {"convert"},
      {"convert", fox},
      {"inspect", fox, "--no-such-option"},
      {"convert", fox, (out / "a.glb").string(), "--units", "furlongs"},
      {"convert", fox, (out / "a.stl").string(), "--units", "mm", "--height-mm", "-5"},
      {"convert", fox, (out / "a.stl").string(), "--units", "mm", "--height-mm", "tall"},
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(cmdline(args));
    expect_bad_input(args);
  }
  EXPECT_TRUE(out.entries().empty());
}

TEST(Usage, BadArgumentsNameTheFile) {
  const std::string fox = (kData / "fox" / "Fox.glb").string();
  ScratchDir out;
  expect_bad_input({"inspect", (out / "does-not-exist.glb").string()}, (out / "does-not-exist.glb").string());
  expect_bad_input({"inspect", out.path().string()}, out.path().string());
  // Output problems name the output file.
  const std::string stl = (out / "a.stl").string();
  expect_bad_input({"convert", fox, stl, "--height-mm", "120"}, stl);
  const std::string xyz = (out / "a.xyz").string();
  expect_bad_input({"convert", fox, xyz}, xyz);
  const std::string nodir = (out / "no" / "such" / "dir" / "a.glb").string();
  expect_bad_input({"convert", fox, nodir}, nodir);
  // --pose problems name the input.
  expect_bad_input({"convert", fox, (out / "a.glb").string(), "--pose", "Dance@0.3"}, fox);
  expect_bad_input({"convert", fox, (out / "a.glb").string(), "--pose", "Walk@-1"}, fox);
  expect_bad_input({"convert", fox, (out / "a.glb").string(), "--pose", "Walk"}, fox);
  expect_bad_input({"convert", fox, (out / "a.glb").string(), "--pose", "Walk@soon"}, fox);
  EXPECT_TRUE(out.entries().empty());
}

TEST(Usage, UnknownClipMessageListsTheClips) {
  ScratchDir out;
  const RunResult r = chimera_run({"convert", (kData / "fox" / "Fox.glb").string(), (out / "a.glb").string(),
                                   "--pose", "Dance@0.3"});
  ASSERT_EQ(r.exit_code, 2) << r.err;
  for (const char* clip : {"Survey", "Walk", "Run"}) EXPECT_NE(r.err.find(clip), std::string::npos) << r.err;
}

// Subcommand names listed in the "Subcommands:" section of a help text.
std::vector<std::string> listed_subcommands(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream s(help);
  bool in_section = false;
  for (std::string line; std::getline(s, line);) {
    if (line.rfind("Subcommands:", 0) == 0) {
      in_section = true;
      continue;
    }
    if (!in_section) continue;
    if (line.size() < 3 || line[0] != ' ') {
      if (!line.empty()) in_section = false;
      continue;
    }
    std::istringstream w(line);
    std::string name;
    w >> name;
    if (!name.empty()) names.push_back(name);
  }
  return names;
}

// Every command path from `chimera --help` down ({"inspect"}, {"repo", "list"}, ...), so that new
// commands and nested ones are covered without editing this test.
std::vector<std::vector<std::string>> command_paths() {
  std::vector<std::vector<std::string>> all, todo{{}};
  while (!todo.empty()) {
    const auto path = todo.back();
    todo.pop_back();
    auto args = path;
    args.push_back("--help");
    for (const auto& name : listed_subcommands(chimera_run(args).out)) {
      auto child = path;
      child.push_back(name);
      if (all.size() < 200) {
        all.push_back(child);
        todo.push_back(child);
      }
    }
  }
  return all;
}

TEST(Help, EveryCommandHasHelp) {
  const RunResult top = chimera_run({"--help"});
  EXPECT_EQ(top.exit_code, 0) << top.err;
  EXPECT_NE(top.out.find("Usage"), std::string::npos) << top.out;
  const auto paths = command_paths();
  EXPECT_GE(paths.size(), 2u) << top.out;
  for (const char* required : {"inspect", "convert"})
    EXPECT_NE(std::find(paths.begin(), paths.end(), std::vector<std::string>{required}), paths.end())
        << required << " not in\n" << top.out;
  for (const auto& path : paths) {
    for (const char* flag : {"--help", "-h"}) {
      auto args = path;
      args.push_back(flag);
      SCOPED_TRACE(cmdline(args));
      const RunResult r = chimera_run(args);
      EXPECT_EQ(r.exit_code, 0) << describe(args, r);
      EXPECT_NE(r.out.find(path.back()), std::string::npos) << r.out;
      EXPECT_NE(r.out.find("--help"), std::string::npos) << r.out;
      EXPECT_EQ(r.err, "");
    }
  }
}

TEST(Help, VersionExitsZero) {
  const RunResult r = chimera_run({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("chimera ", 0), 0u) << r.out;
}

// ---------------------------------------------------------------------------------------------
// inspect --json on the bundled characters: welded topology, skeleton and clips as documented in
// data/README.txt and data/*/SOURCE.txt.

struct ClipSpec {
  std::string name;
  double duration;
};

struct Character {
  std::string file;          // under data/
  int vertices = -1;         // welded; -1: not checked
  int triangles = 0;
  int components = 1;
  bool closed = true;
  int genus = 0;             // checked when closed
  int boundary_edges = -1;   // -1: only "> 0" when open
  int joints = 0;
  int clips = 0;
  std::vector<ClipSpec> named_clips;  // checked when given
};

const std::vector<Character> kCharacters = {
    {"fox/Fox.glb", 290, 576, 1, true, 0, 0, 24, 3, {{"Survey", 3.416667}, {"Walk", 0.708333}, {"Run", 1.158333}}},
    {"cesium_man/CesiumMan.glb", 2338, 4672, 1, true, 0, 0, 19, 1, {}},
    {"rigged_figure/RiggedFigure.glb", 130, 256, 1, true, 0, 0, 19, 1, {}},
    // data/README.txt says 1805 vertices and 86 border edges for snoutx10k, measured some other way;
    // welding the file's float positions bit-identically (our rule; re-counted by a separate python
    // reader of the raw IQM arrays) gives 1812 vertices, 110 boundary and 2 non-manifold edges.
    {"snoutx10k/snoutx10k.iqm", 1812, 3520, 10, false, -1, 110, 75, 12, {}},
    {"frankie/Frankie.iqm", 2456, 4794, 11, false, -1, 96, 52, 12, {}},
    {"man/man.off", 17495, 34986, 1, true, 0, 0, 0, 0, {}},
    {"armadillo/armadillo.off", 26002, 52000, 1, true, 0, 0, 0, 0, {}},
    {"camel/camel.off", 9770, 19536, 1, true, 0, 0, 0, 0, {}},
    {"elephant/elephant.off", 2775, 5558, 1, true, 3, 0, 0, 0, {}},
    {"dino/dino.off", 3916, 7828, 1, true, 0, 0, 0, 0, {}},
};

class BundledCharacter : public ::testing::TestWithParam<Character> {};

TEST_P(BundledCharacter, InspectReportsWeldedTopologyRigAndClips) {
  const Character& c = GetParam();
  const json j = inspect_json(kData / c.file);
  ASSERT_FALSE(j.empty());
  if (c.vertices >= 0) EXPECT_EQ(j["vertices"], c.vertices);
  EXPECT_EQ(j["triangles"], c.triangles);
  EXPECT_EQ(j["components"], c.components);
  EXPECT_EQ(j["closed"], c.closed);
  if (c.closed) {
    EXPECT_EQ(j["boundary_edges"], 0);
    EXPECT_EQ(j["nonmanifold_edges"], 0);
    EXPECT_EQ(j["manifold"], true);
    EXPECT_EQ(j["oriented"], true);
    EXPECT_EQ(j["genus"], c.genus);
    EXPECT_GT(j["volume"].get<double>(), 0) << "closed and outward oriented means positive volume";
  } else {
    EXPECT_GT(j["boundary_edges"].get<int>(), 0);
    if (c.boundary_edges >= 0) EXPECT_EQ(j["boundary_edges"], c.boundary_edges);
    EXPECT_TRUE(j["genus"].is_null());
  }
  EXPECT_EQ(j["joints"], c.joints);
  EXPECT_EQ(j["joint_list"].size(), static_cast<size_t>(c.joints));
  if (c.joints > 0) {
    EXPECT_GE(j["max_influences"].get<int>(), 1);
  } else {
    EXPECT_EQ(j["max_influences"], 0);
  }
  ASSERT_EQ(j["clips"].size(), static_cast<size_t>(c.clips)) << j["clips"].dump();
  std::set<std::string> names;
  for (const auto& clip : j["clips"]) {
    names.insert(clip["name"].get<std::string>());
    // >= 0: a one-frame clip (snoutx10k's "jump") is a pose, with duration 0.
    EXPECT_GE(clip["duration"].get<double>(), 0) << clip.dump();
    EXPECT_GT(clip["keys"].get<int>(), 0) << clip.dump();
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(c.clips)) << "clip names must be unique: " << j["clips"].dump();
  for (size_t k = 0; k < c.named_clips.size() && k < j["clips"].size(); ++k) {
    EXPECT_EQ(j["clips"][k]["name"], c.named_clips[k].name);
    EXPECT_NEAR(j["clips"][k]["duration"].get<double>(), c.named_clips[k].duration, 1e-3);
  }
  const auto& lo = j["bbox"]["min"];
  const auto& hi = j["bbox"]["max"];
  for (int a = 0; a < 3; ++a) EXPECT_LT(lo[a].get<double>(), hi[a].get<double>());
}

TEST_P(BundledCharacter, PlainInspectPrintsASummary) {
  const Character& c = GetParam();
  const RunResult r = chimera_run({"inspect", (kData / c.file).string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("triangles " + std::to_string(c.triangles)), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(Data, BundledCharacter, ::testing::ValuesIn(kCharacters),
                         [](const ::testing::TestParamInfo<Character>& info) {
                           std::string n = fs::path(info.param.file).stem().string();
                           for (auto& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(Inspect, FoxDocumentedClipDurations) {
  // Survey 3.42 s, Walk 0.71 s, Run 1.16 s (data/fox/SOURCE.txt), to the frame.
  const json j = inspect_json(kData / "fox" / "Fox.glb");
  ASSERT_FALSE(j.empty());
  ASSERT_EQ(j["clips"].size(), 3u);
  EXPECT_NEAR(j["clips"][0]["duration"].get<double>(), 3.42, 0.01);
  EXPECT_NEAR(j["clips"][1]["duration"].get<double>(), 0.71, 0.01);
  EXPECT_NEAR(j["clips"][2]["duration"].get<double>(), 1.16, 0.01);
}

TEST(Inspect, CesiumManAndRiggedFigureClipLengths) {
  const json a = inspect_json(kData / "cesium_man" / "CesiumMan.glb");
  const json b = inspect_json(kData / "rigged_figure" / "RiggedFigure.glb");
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  ASSERT_EQ(a["clips"].size(), 1u);
  ASSERT_EQ(b["clips"].size(), 1u);
  EXPECT_NEAR(a["clips"][0]["duration"].get<double>(), 2.0, 1e-3);
  EXPECT_NEAR(b["clips"][0]["duration"].get<double>(), 1.25, 1e-3);
}

TEST(Inspect, BvhLoadsAsMotion) {
  const json j = inspect_json(kData / "mocap_cmu_131" / "131_01.bvh");
  ASSERT_FALSE(j.empty());
  EXPECT_EQ(j["triangles"], 0);
  // 31 joints (ROOT and JOINT) and 7 End Sites, which the reader keeps as leaf joints (bone tips).
  EXPECT_EQ(j["joints"], 31 + 7);
  int tips = 0;
  for (const auto& jt : j["joint_list"]) tips += jt["name"].get<std::string>().ends_with("_End");
  EXPECT_EQ(tips, 7);
  ASSERT_EQ(j["clips"].size(), 1u);
  // 994 frames at 120 fps: the last key is at 993 frame times.
  EXPECT_NEAR(j["clips"][0]["duration"].get<double>(), 993.0 / 120.0, 1e-3);
}

TEST(Inspect, AnimsOptionAttachesClipFiles) {
  // The bundled BVH does not share the fox's joint names, so attaching it is a clear error.
  const std::string fox = (kData / "fox" / "Fox.glb").string();
  const std::string bvh = (kData / "mocap_cmu_131" / "131_01.bvh").string();
  expect_bad_input({"inspect", fox, "--anims", bvh}, bvh);
  // The Frankie base model with one clip attached explicitly on top of its 12 siblings.
  const json j = inspect_json(kData / "frankie" / "Frankie.iqm",
                              {"--anims", (kData / "frankie" / "Frankie_Run.iqm").string()});
  if (j.empty()) return;
  EXPECT_EQ(j["clips"].size(), 13u) << j["clips"].dump();
}

// ---------------------------------------------------------------------------------------------
// convert: posing and printing.

// Largest distance from a point of A to its nearest point of B (brute force: test meshes are small).
double directed_hausdorff(const chimera::MatrixX3d& A, const chimera::MatrixX3d& B) {
  double worst = 0;
  for (int i = 0; i < A.rows(); ++i) {
    double best = INFINITY;
    for (int k = 0; k < B.rows(); ++k) best = std::min(best, (A.row(i) - B.row(k)).squaredNorm());
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

TEST(Convert, PoseMovesVerticesToTheSampledPose) {
  const fs::path fox = kData / "fox" / "Fox.glb";
  ScratchDir out;
  const fs::path rest = out / "rest.glb", posed = out / "posed.glb";
  RunResult r = chimera_run({"convert", fox.string(), rest.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = chimera_run({"convert", fox.string(), posed.string(), "--pose", "Walk@0.3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");

  auto a = chimera::io::load_model(rest);
  auto b = chimera::io::load_model(posed);
  ASSERT_TRUE(a.ok()) << a.error().what();
  ASSERT_TRUE(b.ok()) << b.error().what();
  ASSERT_EQ(a->mesh.num_faces(), b->mesh.num_faces());
  ASSERT_EQ(a->mesh.num_vertices(), b->mesh.num_vertices());
  const double diag = chimera::bounding_box(a->mesh.V).diagonal();
  // Posed differs from rest by more than 1% of the size...
  EXPECT_GT(directed_hausdorff(b->mesh.V, a->mesh.V), 0.01 * diag);
  // ...and is exactly our own skinning of the source at Walk, 0.3 s (float precision of glb).
  auto src = chimera::io::load_model(fox);
  ASSERT_TRUE(src.ok()) << src.error().what();
  const chimera::Clip* walk = src->find_clip("Walk");
  ASSERT_NE(walk, nullptr);
  const chimera::MatrixX3d expected = chimera::pose_vertices(*src, chimera::sample_clip(src->skeleton, *walk, 0.3));
  EXPECT_LT(directed_hausdorff(b->mesh.V, expected), 1e-4 * diag);
  EXPECT_LT(directed_hausdorff(expected, b->mesh.V), 1e-4 * diag);
  // The posed file keeps the rig: its rest pose is the new pose, and the clips are still there.
  EXPECT_EQ(b->skeleton.size(), 24);
  EXPECT_EQ(b->clips.size(), 3u);
}

struct Stl {
  std::vector<std::array<float, 12>> facets;  // normal, then three corners
  bool ok = false;
  std::string problem;
};

Stl read_binary_stl(const fs::path& p) {
  Stl s;
  const std::string bytes = chimera::test::read_text(p);
  if (bytes.size() < 84) {
    s.problem = "shorter than the 84-byte header";
    return s;
  }
  if (bytes.rfind("solid", 0) == 0 && bytes.find("facet") != std::string::npos && bytes.size() < 84 + 50) {
    s.problem = "ASCII STL";
    return s;
  }
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  if (bytes.size() != 84 + 50ull * n) {
    s.problem = "size " + std::to_string(bytes.size()) + " does not match " + std::to_string(n) + " facets";
    return s;
  }
  s.facets.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) std::memcpy(s.facets[i].data(), bytes.data() + 84 + 50ull * i, 48);
  s.ok = true;
  return s;
}

void expect_print_height(const std::string& rel, int triangles) {
  SCOPED_TRACE(rel);
  ScratchDir out;
  const fs::path stl = out / "part.stl";
  const RunResult r =
      chimera_run({"convert", (kData / rel).string(), stl.string(), "--units", "mm", "--height-mm", "120"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(out.entries().size(), 1u) << "only the STL may be written";
  const Stl s = read_binary_stl(stl);
  ASSERT_TRUE(s.ok) << s.problem;
  EXPECT_EQ(static_cast<int>(s.facets.size()), triangles);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  int bad_normals = 0;
  for (const auto& f : s.facets) {
    Eigen::Vector3d c[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = Eigen::Vector3d(f[3 + 3 * k], f[4 + 3 * k], f[5 + 3 * k]);
      lo = lo.cwiseMin(c[k]);
      hi = hi.cwiseMax(c[k]);
    }
    // Slicers reject zero normals: each must be unit and agree with the winding.
    const Eigen::Vector3d n(f[0], f[1], f[2]), g = (c[1] - c[0]).cross(c[2] - c[0]);
    if (g.norm() > 1e-9 && (std::abs(n.norm() - 1) > 1e-3 || n.dot(g.normalized()) < 0.99)) ++bad_normals;
  }
  // +Z up, 120 mm tall, resting on the bed.
  EXPECT_NEAR(hi.z() - lo.z(), 120.0, 1e-3);
  EXPECT_NEAR(lo.z(), 0.0, 1e-4);
  EXPECT_EQ(bad_normals, 0);
}

TEST(Convert, MillimetreStlIsTheRequestedHeight) {
  expect_print_height("fox/Fox.glb", 576);
  expect_print_height("elephant/elephant.off", 5558);
}

TEST(Convert, JsonSummary) {
  ScratchDir out;
  const fs::path glb = out / "fox.glb";
  const RunResult r = chimera_run({"convert", (kData / "fox" / "Fox.glb").string(), glb.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["output"], glb.string());
  EXPECT_EQ(j["triangles"], 576);
  EXPECT_EQ(j["joints"], 24);
  EXPECT_EQ(j["clips"], 3);
}

}  // namespace
