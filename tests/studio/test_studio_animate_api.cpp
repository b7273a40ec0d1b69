// SPDX-License-Identifier: GPL-3.0-or-later
// POST /api/animate and /api/bvh against a real `chimera serve` over an ingested Fox and
// CesiumMan: refused requests (each a 4xx with a one-line message and no job), a walk on the Fox
// whose glb is the one `chimera animate --gait walk` writes, a BVH retarget on CesiumMan from the
// bundled motions and from an uploaded one, the upload's checks, and a cancelled job.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

#include "../cli/process.hpp"
#include "chimera/io/load.hpp"
#include "chimera/repo/repository.hpp"
#include "studio_client.hpp"
#include "studio_server.hpp"

// Last: its system headers' macros clash with Eigen's templates (pulled in by the chimera headers).
#include <httplib.h>

using chimera::test::raw_get;
using chimera::test::read_text;
using chimera::test::ScratchDir;
using chimera::test::StudioProcess;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using chimera::test::kData;
using chimera::test::kWeb;
// 131_03: CesiumMan with 131_01 bends his left elbow to 9.0x edge stretch, over the surface check's
// limit (animate refuses it, docs/ANIMATE.md); 131_03 stays at 6.7x.
const std::string kBvh = "mocap_cmu_131/131_03.bvh";

class StudioAnimateApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    auto r = chimera::test::chimera_run({"ingest", "--quiet", "--repo", repo().string(),
                                         (kData / "fox" / "Fox.glb").string(),
                                         (kData / "cesium_man" / "CesiumMan.glb").string()});
    ingest_ok_ = r.exit_code == 0;
    if (!ingest_ok_) return;
    // A creature without legs: the Fox with its leg labels taken away.
    auto repo_r = chimera::repo::Repository::open(repo(), false);
    if (!repo_r) { ingest_ok_ = false; return; }
    auto fox = repo_r->load("Fox");
    auto rec = repo_r->find("Fox");
    if (!fox || !rec || !*rec) { ingest_ok_ = false; return; }
    for (auto& j : fox->skeleton.joints)
      if (j.label.find("leg") != std::string::npos) j.label = "";
    chimera::repo::EntryRecord legless = **rec;
    legless.name = "Legless";
    legless.source_hash = std::string(64, '0');
    fox->meta.name = "Legless";
    ingest_ok_ = static_cast<bool>(repo_r->add(*fox, legless));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!fs::exists(kWeb / "node_modules" / "three" / "build" / "three.module.js"))
      GTEST_FAIL() << "web/node_modules/three is missing: run scripts/bootstrap (npm ci in web/)";
    ASSERT_TRUE(ingest_ok_) << "chimera ingest of the Fox and CesiumMan failed";
    server_ = std::make_unique<StudioProcess>(repo(), kWeb);
    ASSERT_TRUE(server_->ok()) << "chimera serve did not start";
  }
  static fs::path repo() { return *dir_ / "repo"; }
  httplib::Client client() const { return chimera::test::studio_client(server_->port(), 120); }
  json get_json(const std::string& path) { return chimera::test::studio_get_json(server_->port(), path); }
  httplib::Result post(const std::string& body) { return client().Post("/api/animate", body, "application/json"); }
  json wait_job(const std::string& id, double timeout_s = 300) {
    return chimera::test::studio_wait_job(server_->port(), id, timeout_s);
  }
  std::string start(const json& body, const std::string& path = "/api/animate") {
    auto r = client().Post(path.c_str(), body.dump(), "application/json");
    EXPECT_TRUE(r);
    if (!r) return "";
    EXPECT_EQ(r->status, 202) << r->body;
    const json j = json::parse(r->body, nullptr, false);
    return j.is_object() && j.contains("job") ? j["job"].get<std::string>() : "";
  }
  // Downloads url into a file and loads it.
  chimera::Result<chimera::RiggedModel> fetch_model(const std::string& url, const fs::path& on_disk) {
    auto r = client().Get(url.c_str());
    EXPECT_TRUE(r) << url;
    if (!r) return chimera::bad_input(url, "no answer");
    EXPECT_EQ(r->status, 200) << url << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
    EXPECT_EQ(r->body, read_text(on_disk)) << url;
    const fs::path local = *dir_ / ("download-" + on_disk.parent_path().filename().string() + ".glb");
    std::ofstream(local, std::ios::binary) << r->body;
    return chimera::io::load_model(local);
  }

  static ScratchDir* dir_;
  static bool ingest_ok_;
  std::unique_ptr<StudioProcess> server_;
};
ScratchDir* StudioAnimateApi::dir_ = nullptr;
bool StudioAnimateApi::ingest_ok_ = false;

}  // namespace

TEST_F(StudioAnimateApi, BadRequestsAre4xxWithAMessage) {
  const size_t jobs_before = get_json("/api/jobs")["jobs"].size();
  struct Case {
    std::string body;
    int status;
    std::string says;  // part of the message
  };
  const std::vector<Case> cases = {
      {"{not json", 400, "JSON"},
      {"[1, 2]", 400, "object"},
      {json{{"mode", "walk"}}.dump(), 400, "\"name\""},
      {json{{"name", "Fox"}, {"evo", 1}, {"mode", "walk"}}.dump(), 400, "not both"},
      {json{{"name", "Fox"}}.dump(), 400, "mode"},
      {json{{"name", "Fox"}, {"mode", "gallop"}}.dump(), 400, "mode"},
      {json{{"name", "Fox"}, {"mode", 3}}.dump(), 400, "mode"},
      {json{{"name", "Fox"}, {"mode", "walk"}, {"speed", 2}}.dump(), 400, "unknown field"},
      {json{{"name", "Fox"}, {"mode", "bvh"}}.dump(), 400, "needs \"bvh\""},
      {json{{"name", "Fox"}, {"mode", "walk"}, {"bvh", kBvh}}.dump(), 400, "mode \"bvh\" only"},
      {json{{"name", "Fox"}, {"mode", "bvh"}, {"bvh", "no/such.bvh"}}.dump(), 404, "no motion"},
      {json{{"name", "Fox"}, {"mode", "bvh"}, {"bvh", "../fox/Fox.glb"}}.dump(), 404, "no motion"},
      {json{{"name", "Fox"}, {"mode", "bvh"}, {"bvh", 5}}.dump(), 400, "motion name"},
      {json{{"name", 7}, {"mode", "walk"}}.dump(), 400, "entry name"},
      {json{{"name", "../Fox"}, {"mode", "walk"}}.dump(), 400, "entry name"},
      {json{{"name", "NoSuchEntry"}, {"mode", "walk"}}.dump(), 404, "no entry"},
      {json{{"evo", "x1"}, {"mode", "walk"}}.dump(), 400, "suggestion id"},
      {json{{"evo", -3}, {"mode", "walk"}}.dump(), 400, "suggestion id"},
      {json{{"evo", 3}, {"mode", "walk"}}.dump(), 409, "no evolution"},
      // The library's own refusals.
      {json{{"name", "Legless"}, {"mode", "walk"}}.dump(), 400, "gait: the skeleton has no legs"},
      {json{{"name", "Legless"}, {"mode", "trot"}}.dump(), 400, "gait: the skeleton has no legs"},
      {json{{"name", "Fox"}, {"mode", "flap"}}.dump(), 400, "flap: the skeleton has no wings"},
  };
  for (const auto& c : cases) {
    auto r = post(c.body);
    ASSERT_TRUE(r) << c.body;
    EXPECT_EQ(r->status, c.status) << c.body << " -> " << r->body;
    const json j = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(j.is_object() && j.contains("error")) << c.body << " -> " << r->body;
    const std::string m = j["error"];
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find(c.says), std::string::npos) << c.body << " -> " << m;
  }
  auto g = client().Get("/api/animate");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->status, 405);
  EXPECT_EQ(g->get_header_value("Allow"), "POST");
  // Nothing was queued.
  EXPECT_EQ(get_json("/api/jobs")["jobs"].size(), jobs_before);
  // Files under /api/animation/ go through the traversal checks.
  for (const std::string& t : std::vector<std::string>{"/api/animation/0123456789abcdef/Fox.glb", "/api/animation/nope/Fox.glb",
                               "/api/animation/0123456789abcdef/../../repo/Fox.glb", "/api/animation/%2e%2e/Fox.glb",
                               "/api/animation/0123456789abcdef/Fox.json", "/api/animation/x"}) {
    auto r = raw_get(server_->port(), t);
    EXPECT_TRUE(r.status == 400 || r.status == 403 || r.status == 404) << t << " -> " << r.status;
    EXPECT_TRUE(json::parse(r.body, nullptr, false).contains("error")) << t << ": " << r.body;
  }
}

TEST_F(StudioAnimateApi, WalkOnTheFoxIsTheClisWalk) {
  const auto status = get_json("/api/status");
  EXPECT_NE(std::find(status["job_kinds"].begin(), status["job_kinds"].end(), "animate"), status["job_kinds"].end());
  const std::string id = start({{"name", "Fox"}, {"mode", "walk"}});
  ASSERT_FALSE(id.empty());
  const json job = wait_job(id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["kind"], "animate");
  EXPECT_DOUBLE_EQ(job["progress"].get<double>(), 1.0);
  const json& res = job["result"];
  EXPECT_EQ(res["mode"], "walk");
  EXPECT_EQ(res["clip"], "walk");
  EXPECT_EQ(res["legs"], 4);
  EXPECT_EQ(res["glb"], "/api/animation/" + id + "/Fox.glb");
  const fs::path out = repo() / "studio" / "animation" / id / "Fox.glb";
  ASSERT_TRUE(fs::is_regular_file(out));
  auto fox = chimera::io::load_model(repo() / "Fox.glb");
  ASSERT_TRUE(fox);
  auto m = fetch_model(res["glb"], out);
  ASSERT_TRUE(m) << m.error().what();
  ASSERT_EQ(m->clips.size(), fox->clips.size() + 1);
  EXPECT_EQ(m->clips.front().name, "walk");
  EXPECT_GT(m->clips.front().duration(), 0.5);
  EXPECT_EQ(res["clip_list"].size(), m->clips.size());
  for (size_t i = 0; i < fox->clips.size(); ++i) EXPECT_EQ(m->clips[i + 1].name, fox->clips[i].name);
  EXPECT_EQ(m->mesh.V.rows(), fox->mesh.V.rows());
  // The same code as the CLI: `chimera animate --gait walk` writes the same file.
  const fs::path cli = *dir_ / "cli-walk.glb";
  auto r = chimera::test::chimera_run({"animate", (repo() / "Fox.glb").string(), "--gait", "walk", "--out", cli.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(cli), read_text(out));
  // A second walk gets a directory of its own; the first is untouched.
  const std::string id2 = start({{"name", "Fox"}, {"mode", "trot"}});
  const json job2 = wait_job(id2);
  ASSERT_EQ(job2["state"], "done") << job2.dump();
  EXPECT_EQ(job2["result"]["clip"], "trot");
  EXPECT_EQ(read_text(cli), read_text(out));
  // The job and its result survive a restart, and the file is still served.
  server_ = std::make_unique<StudioProcess>(repo(), kWeb);
  ASSERT_TRUE(server_->ok());
  EXPECT_EQ(get_json("/api/jobs/" + id)["result"], res);
  EXPECT_EQ(client().Get(res["glb"].get<std::string>().c_str())->status, 200);
}

TEST_F(StudioAnimateApi, BvhRetargetOnCesiumManFromBundledAndUploaded) {
  const json list = get_json("/api/bvh");
  ASSERT_TRUE(list.contains("motions")) << list.dump();
  bool bundled = false;
  for (const auto& mo : list["motions"])
    if (mo["name"] == kBvh) {
      bundled = true;
      EXPECT_EQ(mo["source"], "bundled");
      EXPECT_GT(mo["duration_s"].get<double>(), 1.0);
      EXPECT_GT(mo["joints"].get<int>(), 10);
    }
  ASSERT_TRUE(bundled) << list.dump();
  const std::string id = start({{"name", "CesiumMan"}, {"mode", "bvh"}, {"bvh", kBvh}});
  ASSERT_FALSE(id.empty());
  const json job = wait_job(id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  const json& res = job["result"];
  EXPECT_EQ(res["mode"], "bvh");
  EXPECT_EQ(res["bvh"], kBvh);
  EXPECT_EQ(res["clip"], "131_03");
  EXPECT_GE(res["mapped_joints"].get<int>(), 10);
  auto m = fetch_model(res["glb"], repo() / "studio" / "animation" / id / "CesiumMan.glb");
  ASSERT_TRUE(m) << m.error().what();
  EXPECT_EQ(m->clips.front().name, "131_03");
  EXPECT_EQ(static_cast<int>(m->clips.front().channels.size()), res["channels"].get<int>());
  EXPECT_NEAR(m->clips.front().duration(), res["duration_s"].get<double>(), 1e-3);

  // Uploads: checked by the loader, stored once, listed, and retargeted like the bundled ones.
  auto up = [&](const std::string& filename, const std::string& body) {
    return client().Post(("/api/bvh?filename=" + filename).c_str(), body, "application/octet-stream");
  };
  const std::string motion = read_text(kData / "mocap_cmu_131" / "131_03.bvh");
  auto a = up("mine.bvh", motion);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->status, 201) << a->body;
  EXPECT_EQ(json::parse(a->body)["name"], "uploaded/mine.bvh");
  auto again = up("mine.bvh", motion);
  EXPECT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(json::parse(again->body)["status"], "unchanged");
  EXPECT_EQ(up("junk.bvh", "HIERARCHY\nROOT Hips\n{ nonsense")->status, 400);
  EXPECT_EQ(up("mine.txt", motion)->status, 415);
  EXPECT_EQ(up("empty.bvh", "")->status, 400);
  EXPECT_EQ(read_text(repo() / "studio" / "bvh" / "mine.bvh"), motion);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(repo() / "studio" / "bvh")) (void)e, ++files;
  EXPECT_EQ(files, 1u);  // the refused ones left nothing
  bool listed = false;
  const json after = get_json("/api/bvh");
  for (const auto& mo : after["motions"]) listed |= mo["name"] == "uploaded/mine.bvh" && mo["source"] == "uploaded";
  EXPECT_TRUE(listed);
  const std::string id2 = start({{"name", "CesiumMan"}, {"mode", "bvh"}, {"bvh", "uploaded/mine.bvh"}});
  const json job2 = wait_job(id2);
  ASSERT_EQ(job2["state"], "done") << job2.dump();
  EXPECT_EQ(job2["result"]["clip"], "mine");  // a BVH's clip is named after its file

  // --data chooses the bundled motions (none in an empty directory) and the size limit holds.
  const fs::path empty = *dir_ / "no-data";
  fs::create_directories(empty);
  server_ = std::make_unique<StudioProcess>(repo(), kWeb, std::vector<std::string>{"--data", empty.string(), "--max-upload-mb", "1"});
  ASSERT_TRUE(server_->ok());
  const json only = get_json("/api/bvh");
  ASSERT_EQ(only["count"], 1) << only.dump();
  EXPECT_EQ(only["motions"][0]["name"], "uploaded/mine.bvh");
  auto big = up("big.bvh", motion + motion);
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_EQ(post(json{{"name", "CesiumMan"}, {"mode", "bvh"}, {"bvh", kBvh}}.dump())->status, 404);
}

TEST_F(StudioAnimateApi, CancelLeavesNoFiles) {
  // One worker: an animate queued behind a fabrication is still queued when the cancel arrives.
  const std::string blocker = start({{"name", "Fox"}, {"clip", "Survey"}, {"height_mm", 160}}, "/api/fabricate");
  ASSERT_FALSE(blocker.empty());
  const std::string id = start({{"name", "Fox"}, {"mode", "survey"}});
  ASSERT_FALSE(id.empty());
  auto c = client().Post(("/api/jobs/" + id + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->status, 202) << c->body;
  client().Post(("/api/jobs/" + blocker + "/cancel").c_str(), "", "application/json");
  const json job = wait_job(id);
  EXPECT_EQ(job["state"], "cancelled") << job.dump();
  wait_job(blocker);
  EXPECT_FALSE(fs::exists(repo() / "studio" / "animation" / id));
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(repo() / "studio" / "animation", ec))
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
  // A finished job cannot be cancelled.
  const std::string done = start({{"name", "Fox"}, {"mode", "survey"}});
  ASSERT_EQ(wait_job(done)["state"], "done");
  EXPECT_EQ(client().Post(("/api/jobs/" + done + "/cancel").c_str(), "", "application/json")->status, 409);
}

TEST_F(StudioAnimateApi, SuggestionOfTheCurrentRunGetsAMotion) {
  const std::string run = start({{"from", {"Fox", "CesiumMan"}}, {"count", 2}, {"seed", 3}}, "/api/evolve");
  ASSERT_FALSE(run.empty());
  const json ej = wait_job(run, 600);
  ASSERT_EQ(ej["state"], "done") << ej.dump();
  const json evo = get_json("/api/evolution");
  ASSERT_FALSE(evo["suggestions"].empty()) << evo.dump();
  const json& s = evo["suggestions"][0];
  const int sid = s["id"];
  EXPECT_EQ(post(json{{"evo", 999999}, {"mode", "survey"}}.dump())->status, 404);
  // The id may come as a number or as the digits of the creature view's route.
  const std::string id = start({{"evo", std::to_string(sid)}, {"mode", "survey"}});
  ASSERT_FALSE(id.empty());
  const json job = wait_job(id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["params"]["evo"], sid);
  EXPECT_EQ(job["result"]["source"]["evo"], sid);
  const std::string file = job["result"]["file"];
  auto m = fetch_model(job["result"]["glb"], repo() / "studio" / "animation" / id / file);
  ASSERT_TRUE(m) << m.error().what();
  EXPECT_EQ(m->clips.front().name, "survey");
  // The suggestion itself is unchanged: its clips are the new file's after the first.
  auto r = client().Get(s["glb"].get<std::string>().c_str());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const fs::path orig = *dir_ / "suggestion.glb";
  std::ofstream(orig, std::ios::binary) << r->body;
  auto o = chimera::io::load_model(orig);
  ASSERT_TRUE(o);
  ASSERT_EQ(m->clips.size(), o->clips.size() + 1);
  EXPECT_EQ(m->mesh.F.rows(), o->mesh.F.rows());
}
