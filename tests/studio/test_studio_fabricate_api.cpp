// SPDX-License-Identifier: GPL-3.0-or-later
// POST /api/fabricate against a real `chimera serve` over an ingested Fox: refused requests (bad
// JSON, unknown entry, unknown joints, bad pins), a fabrication whose pins change a joint's type
// and whose files download byte for byte with their content types, traversal under
// /api/fabrication/, a failed job with the library's one-line message, and cancel.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

#include "../cli/process.hpp"
#include "studio_client.hpp"
#include "studio_server.hpp"

// Last: its system headers' macros clash with Eigen's templates (pulled in by the chimera headers).
#include <httplib.h>

using chimera::test::raw_get;
using chimera::test::ScratchDir;
using chimera::test::StudioProcess;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using chimera::test::kData;
using chimera::test::kWeb;

// Three pins around the tail's bone: no plane holds them with the bone, so a ball (the motion
// alone makes the tail a hinge).
const json kTailPins = {{"b_Tail01_012", {{0, 0.5, -1}, {0.7, 0, -1}, {-0.7, 0, -1}}}};

class StudioFabricateApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    auto r = chimera::test::chimera_run({"ingest", "--quiet", "--repo", (*dir_ / "repo").string(),
                                         (kData / "fox" / "Fox.glb").string()});
    ingest_ok_ = r.exit_code == 0;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!fs::exists(kWeb / "node_modules" / "three" / "build" / "three.module.js"))
      GTEST_FAIL() << "web/node_modules/three is missing: run scripts/bootstrap (npm ci in web/)";
    ASSERT_TRUE(ingest_ok_) << "chimera ingest of the Fox failed";
    server_ = std::make_unique<StudioProcess>(repo(), kWeb);
    ASSERT_TRUE(server_->ok()) << "chimera serve did not start";
  }
  static fs::path repo() { return *dir_ / "repo"; }
  httplib::Client client() const { return chimera::test::studio_client(server_->port(), 120); }
  json get_json(const std::string& path) { return chimera::test::studio_get_json(server_->port(), path); }
  httplib::Result post(const std::string& body) {
    return client().Post("/api/fabricate", body, "application/json");
  }
  json wait_job(const std::string& id, double timeout_s = 300) {
    return chimera::test::studio_wait_job(server_->port(), id, timeout_s);
  }
  // Starts a fabrication; the job id, or "" with a test failure.
  std::string start(const json& body) {
    auto r = post(body.dump());
    EXPECT_TRUE(r);
    if (!r) return "";
    EXPECT_EQ(r->status, 202) << r->body;
    const json j = json::parse(r->body, nullptr, false);
    return j.is_object() && j.contains("job") ? j["job"].get<std::string>() : "";
  }

  static ScratchDir* dir_;
  static bool ingest_ok_;
  std::unique_ptr<StudioProcess> server_;
};
ScratchDir* StudioFabricateApi::dir_ = nullptr;
bool StudioFabricateApi::ingest_ok_ = false;

json fox(json extra = json::object()) {
  json b = {{"name", "Fox"}, {"clip", "Survey"}, {"height_mm", 160}};
  for (auto& [k, v] : extra.items()) b[k] = v;
  return b;
}

}  // namespace

TEST_F(StudioFabricateApi, BadRequestsAre4xxWithAMessage) {
  const size_t jobs_before = get_json("/api/jobs")["jobs"].size();
  const std::vector<std::pair<std::string, int>> cases = {
      {"{not json", 400},
      {"[1, 2]", 400},
      {json{{"clip", "Survey"}}.dump(), 400},
      {json{{"name", 7}}.dump(), 400},
      {json{{"name", "../Fox"}}.dump(), 400},
      {json{{"name", "NoSuchEntry"}}.dump(), 404},
      {fox({{"joints", {{"no_such_joint", "ball"}}}}).dump(), 400},
      {fox({{"joints", {{"b_Tail01_012", "knee"}}}}).dump(), 400},
      {fox({{"pins", {{"no_such_joint", {{1, 0, 0}}}}}}).dump(), 400},
      {fox({{"pins", {{"b_Tail01_012", {{0, 0, 0}}}}}}).dump(), 400},
      {fox({{"pins", {{"b_Tail01_012", {{1, 0}}}}}}).dump(), 400},
      {fox({{"pins", {{"b_Tail01_012", json::array()}}}}).dump(), 400},
      {fox({{"pins", "tail"}}).dump(), 400},
      {fox({{"clip", "NoSuchClip"}}).dump(), 400},
      {fox({{"height_mm", -5}}).dump(), 400},
      {fox({{"clearance_mm", "thin"}}).dump(), 400},
      {fox({{"drop_poses", {3}}}).dump(), 400},
      {fox({{"keep", {"no_such_joint"}}}).dump(), 400},
      {fox({{"poses", {{"poses", {{{"joints", {{"no_such_joint", {{"rotate_deg", {0, 0, 10}}}}}}}}}}}}).dump(), 400},
  };
  for (const auto& [body, status] : cases) {
    auto r = post(body);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, status) << body << " -> " << r->body;
    const json j = json::parse(r->body, nullptr, false);
    EXPECT_TRUE(j.is_object() && j.contains("error") && j["error"].get<std::string>().find('\n') == std::string::npos)
        << body << " -> " << r->body;
  }
  auto g = client().Get("/api/fabricate");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->status, 405);
  // Nothing was queued.
  EXPECT_EQ(get_json("/api/jobs")["jobs"].size(), jobs_before);
}

TEST_F(StudioFabricateApi, PinsSetTheTypeAndTheFilesDownload) {
  const std::string id = start(fox({{"pins", kTailPins}}));
  ASSERT_FALSE(id.empty());
  const json job = wait_job(id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["kind"], "fabricate");
  EXPECT_DOUBLE_EQ(job["progress"].get<double>(), 1.0);
  const json& res = job["result"];
  const json& rep = res["report"];
  const fs::path out = repo() / "studio" / "fabrication" / id;
  // The pinned joint is a ball with a cone, from the pins; the others keep their estimate.
  bool found = false;
  for (const auto& j : rep["joints"]) {
    if (j["name"] != "b_Tail01_012") {
      if (j.contains("type_from")) EXPECT_EQ(j["type_from"], "motion") << j["name"];
      continue;
    }
    found = true;
    ASSERT_TRUE(j["kept"].get<bool>());
    EXPECT_EQ(j["type"], "ball");
    EXPECT_EQ(j["type_from"], "pins");
    ASSERT_EQ(j["rotation_limits"].size(), 1u);
    // The widest pin is acos(1 / sqrt(1.49)) = 35 degrees from (0, 0, -1); the cone holds it
    // about the bone, which is no further than that from the pins' mean.
    EXPECT_GT(j["rotation_limits"][0]["max_deg"].get<double>(), 20.0);
    EXPECT_LT(j["rotation_limits"][0]["max_deg"].get<double>(), 180.0);
  }
  EXPECT_TRUE(found);
  // The report on disk is the job's.
  EXPECT_EQ(json::parse(chimera::test::read_text(out / "report.json")), rep);
  // Downloads: the same bytes as the files, with their types.
  auto fetch = [&](const std::string& url, const std::string& type, const fs::path& file) {
    auto r = client().Get(url.c_str());
    ASSERT_TRUE(r) << url;
    ASSERT_EQ(r->status, 200) << url << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), type) << url;
    EXPECT_EQ(r->body, chimera::test::read_text(file)) << url;
    EXPECT_GT(r->body.size(), 100u) << url;
  };
  const json& files = res["files"];
  fetch(files["print_3mf"], "model/3mf", out / "print.3mf");
  EXPECT_EQ(chimera::test::read_text(out / "print.3mf").compare(0, 2, "PK"), 0);  // a zip
  fetch(files["glb"], "model/gltf-binary", repo() / "Fox.glb");
  fetch(files["report"], "application/json", out / "report.json");
  ASSERT_EQ(files["pieces"].size(), rep["pieces"].size());
  ASSERT_GE(files["pieces"].size(), 2u);
  for (const auto& p : files["pieces"]) {
    const std::string url = p["url"];
    fetch(url, "model/stl", out / fs::path(url.substr(url.find("/pieces/") + 1)));
  }
  ASSERT_EQ(files["poses"].size(), 3u);
  for (const auto& p : files["poses"]) {
    const std::string url = p["url"];
    fetch(url, "model/stl", out / fs::path(url.substr(url.find("/poses/") + 1)));
  }
  // Traversal and other files under /api/fabrication/ are refused.
  const std::string base = "/api/fabrication/" + id + "/";
  for (const std::string& t : std::vector<std::string>{base + "../../session.json", base + "pieces/../report.json", base + "%2e%2e/jobs/" + id + ".json",
                               base + "pieces%2ftorso.stl", "/api/fabrication/../repo/Fox.glb",
                               "/api/fabrication/not-a-job/print.3mf", "/api/fabrication/0123456789abcdef/print.3mf",
                               base + "print.txt", base + "nothing.stl"}) {
    auto r = raw_get(server_->port(), t);
    EXPECT_TRUE(r.status == 400 || r.status == 403 || r.status == 404) << t << " -> " << r.status;
    EXPECT_TRUE(json::parse(r.body, nullptr, false).contains("error")) << t << ": " << r.body;
  }
  // A link planted in the output that leads outside is not followed.
  fs::create_symlink(repo() / "index.sqlite", out / "pieces" / "leak.stl");
  EXPECT_EQ(raw_get(server_->port(), base + "pieces/leak.stl").status, 403);
  // The job (and its result) survive a restart.
  server_ = std::make_unique<StudioProcess>(repo(), kWeb);
  ASSERT_TRUE(server_->ok());
  EXPECT_EQ(get_json("/api/jobs/" + id)["result"]["files"], files);
}

TEST_F(StudioFabricateApi, LibraryRefusalIsAFailedJobWithItsMessage) {
  // b_Hip_01 never moves in Survey, so the skeleton optimization removes it; pins on it cannot be
  // honoured, and the job fails with fabricate's one-line reason.
  const std::string id = start(fox({{"pins", {{"b_Hip_01", {{1, 0, 0}}}}}}));
  ASSERT_FALSE(id.empty());
  const json job = wait_job(id);
  ASSERT_EQ(job["state"], "failed") << job.dump();
  const std::string m = job["error"]["message"];
  EXPECT_NE(m.find("b_Hip_01"), std::string::npos) << m;
  EXPECT_NE(m.find("removed"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(job["error"]["kind"], "bad_input");
  EXPECT_FALSE(fs::exists(repo() / "studio" / "fabrication" / id));
}

TEST_F(StudioFabricateApi, CancelStopsAFabrication) {
  const std::string id = start(fox());
  ASSERT_FALSE(id.empty());
  // Cancel once it runs (progress past its first step), so the stop comes through the callback.
  for (int i = 0; i < 600 && get_json("/api/jobs/" + id)["state"] == "queued"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  auto c = client().Post(("/api/jobs/" + id + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(c);
  const json job = wait_job(id);
  if (c->status == 409) GTEST_SKIP() << "the job finished before the cancel arrived";
  EXPECT_EQ(c->status, 202) << c->body;
  EXPECT_EQ(job["state"], "cancelled") << job.dump();
  EXPECT_FALSE(fs::exists(repo() / "studio" / "fabrication" / id));
  // Leaves no temporary directory behind either.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(repo() / "studio" / "fabrication", ec))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}
