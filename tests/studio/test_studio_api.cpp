// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's JSON API against a real `chimera serve` on a loopback port: traversal attempts,
// bad JSON, unknown ids, size limit, bad and good uploads, concurrency, cancel, and state that
// survives a restart; the evolution API: its errors, a run like `chimera evolve`'s, the
// selection, two concurrent continues and a cancel.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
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

std::string read_all(const fs::path& p) { return chimera::test::read_text(p); }

// A copy of the front end in a scratch directory, so a test can plant symlinks in it; three.js
// is linked to the real node_modules.
fs::path scratch_web(const ScratchDir& dir) {
  const fs::path web = dir / "web";
  fs::create_directories(web);
  fs::copy(kWeb / "index.html", web / "index.html");
  fs::copy(kWeb / "js", web / "js", fs::copy_options::recursive);
  fs::copy(kWeb / "css", web / "css", fs::copy_options::recursive);
  fs::create_directory_symlink(fs::canonical(kWeb / "node_modules"), web / "node_modules");
  return web;
}

class StudioApi : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kWeb / "node_modules" / "three" / "build" / "three.module.js"))
      GTEST_FAIL() << "web/node_modules/three is missing: run scripts/bootstrap (npm ci in web/)";
    repo_ = dir_ / "repo";
    web_ = scratch_web(dir_);
    fs::create_directories(dir_ / "outside");
    std::ofstream(dir_ / "outside" / "secret.txt") << "TOP-SECRET-OUTSIDE\n";
    fs::create_symlink(dir_ / "outside" / "secret.txt", web_ / "js" / "leak.js");
    start();
  }
  void start(std::vector<std::string> extra = {}) {
    server_.reset();
    server_ = std::make_unique<StudioProcess>(repo_, web_, extra);
    ASSERT_TRUE(server_->ok()) << "chimera serve did not start";
  }
  httplib::Client client() const { return chimera::test::studio_client(server_->port(), 60); }
  json get_json(const std::string& path) { return chimera::test::studio_get_json(server_->port(), path); }
  int entries() {
    const json j = get_json("/api/repo");
    return j.is_object() ? j.value("count", -1) : -1;
  }
  // Polls a job until it has finished.
  json wait_job(const std::string& id, double timeout_s = 120) {
    return chimera::test::studio_wait_job(server_->port(), id, timeout_s);
  }
  httplib::Result upload(const fs::path& file, const std::string& as = "") {
    httplib::MultipartFormDataItems items = {
        {"file", read_all(file), as.empty() ? file.filename().string() : as, "application/octet-stream"}};
    return client().Post("/api/upload", items);
  }

  ScratchDir dir_;
  fs::path repo_, web_;
  std::unique_ptr<StudioProcess> server_;
};

// Every refusal is a 4xx with a JSON message, and nothing of the file outside leaks.
void expect_refused(const chimera::test::RawResponse& r, const std::string& target) {
  EXPECT_TRUE(r.status == 400 || r.status == 403 || r.status == 404) << target << " -> " << r.status;
  EXPECT_EQ(r.body.find("TOP-SECRET"), std::string::npos) << target;
  EXPECT_EQ(r.body.find("root:"), std::string::npos) << target;
  const json j = json::parse(r.body, nullptr, false);
  EXPECT_TRUE(j.is_object() && j.contains("error")) << target << ": " << r.body;
}

}  // namespace

TEST_F(StudioApi, ServesOwnAssetsAndThree) {
  auto idx = raw_get(server_->port(), "/");
  EXPECT_EQ(idx.status, 200);
  EXPECT_NE(idx.body.find("importmap"), std::string::npos);
  auto three = raw_get(server_->port(), "/vendor/three/build/three.module.js");
  EXPECT_EQ(three.status, 200);
  EXPECT_NE(three.body.find("three.core.js"), std::string::npos);
  EXPECT_EQ(raw_get(server_->port(), "/vendor/three/examples/jsm/loaders/GLTFLoader.js").status, 200);
  EXPECT_EQ(raw_get(server_->port(), "/js/main.js").status, 200);
  // A second server cannot take the same port (no SO_REUSEPORT sharing).
  auto second = chimera::test::chimera_run({"serve", "--repo", (dir_ / "other").string(), "--web", web_.string(),
                                            "--port", std::to_string(server_->port())});
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_EQ(second.err.rfind("chimera: error: ", 0), 0u) << second.err;
  // SIGTERM is a clean stop.
  EXPECT_EQ(server_->stop(), 0);
}

TEST_F(StudioApi, RefusesTraversalInEveryEncoding) {
  const std::vector<std::string> targets = {
      "/../../../../etc/passwd",
      "/js/../../../../etc/passwd",
      "/..%2f..%2f..%2fetc%2fpasswd",
      "/%2e%2e/%2e%2e/etc/passwd",
      "/%2E%2E/%2E%2E/etc/passwd",
      "/.%2e/.%2e/etc/passwd",
      "/%252e%252e/%252e%252e/etc/passwd",
      "/js/..%5c..%5c..%5cetc%5cpasswd",
      "/js\\..\\..\\..\\etc\\passwd",
      "/js/%00main.js",
      "//etc/passwd",
      "/vendor/three/../../../outside/secret.txt",
      "/vendor/three/package.json",
      "/node_modules/three/package.json",
      "/package.json",
      "/api/repo/..%2f..%2foutside%2fsecret.txt",
      "/api/repo/%2e%2e.glb",
      "/api/repo/../../outside/secret.txt",
      "/js/leak.js",  // a symlink in the web directory that points outside it
  };
  for (const auto& t : targets) expect_refused(raw_get(server_->port(), t), t);
  // The symlink is refused as leaving the directory, not merely missing.
  EXPECT_EQ(raw_get(server_->port(), "/js/leak.js").status, 403);
}

TEST_F(StudioApi, RefusesForeignHostsAndOrigins) {
  // DNS rebinding: a foreign name resolved to 127.0.0.1 reads nothing.
  auto r = raw_get(server_->port(), "/api/repo", "", "evil.example:" + std::to_string(server_->port()));
  EXPECT_EQ(r.status, 403);
  EXPECT_EQ(r.body.find("entries"), std::string::npos);
  EXPECT_EQ(raw_get(server_->port(), "/api/repo", "", "localhost:" + std::to_string(server_->port())).status, 200);
  // Cross-site form posts change nothing; our own origin may.
  const std::string self = "http://127.0.0.1:" + std::to_string(server_->port());
  r = raw_get(server_->port(), "/api/upload?filename=x.glb", "Origin: http://evil.example\r\n", "", "POST");
  EXPECT_EQ(r.status, 403);
  r = raw_get(server_->port(), "/api/upload?filename=x.glb", "Origin: " + self + "\r\n", "", "POST");
  EXPECT_EQ(r.status, 400);  // reaches the handler: an empty upload
  EXPECT_EQ(entries(), 0);
}

TEST_F(StudioApi, BadJsonAndUnknownIdsAreClientErrors) {
  auto c = client();
  auto r = c.Post("/api/jobs", "{not json", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(json::parse(r->body).value("error", "").find("bad JSON"), std::string::npos);
  r = c.Put("/api/session", "[1, 2", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  r = c.Put("/api/session", R"({"selected": "Fox"})", "application/json");
  EXPECT_EQ(r->status, 400);
  r = c.Put("/api/session", R"({"selected": ["NoSuchEntry"]})", "application/json");
  EXPECT_EQ(r->status, 404);
  r = c.Post("/api/jobs", R"({"kind": "evolve"})", "application/json");
  EXPECT_EQ(r->status, 400);
  r = c.Post("/api/jobs", R"({"kind": "ingest", "upload": "../../etc"})", "application/json");
  EXPECT_EQ(r->status, 400);
  r = c.Post("/api/jobs", R"({"kind": "ingest", "upload": "0123456789abcdef"})", "application/json");
  EXPECT_EQ(r->status, 404);
  r = c.Post("/api/jobs", R"([])", "application/json");
  EXPECT_EQ(r->status, 400);
  for (const char* path : {"/api/jobs/ffffffffffffffff", "/api/jobs/nope", "/api/repo/NoSuch.glb", "/api/repo/NoSuch",
                           "/api/nothing", "/api/repo/a/b"}) {
    auto g = c.Get(path);
    ASSERT_TRUE(g) << path;
    EXPECT_EQ(g->status, 404) << path;
    EXPECT_TRUE(json::parse(g->body, nullptr, false).contains("error")) << path;
  }
  r = c.Post("/api/jobs/ffffffffffffffff/cancel", "", "application/json");
  EXPECT_EQ(r->status, 404);
  auto d = c.Delete("/api/repo");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->status, 405);
  // The server is still there and answers normally.
  EXPECT_EQ(entries(), 0);
}

TEST_F(StudioApi, UploadOverTheLimitIs413AndChangesNothing) {
  start({"--max-upload-mb", "1"});
  const std::string big(3u << 20, 'x');
  auto r = client().Post("/api/upload?filename=big.glb", big, "application/octet-stream");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_NE(json::parse(r->body, nullptr, false).value("error", "").find("limit"), std::string::npos) << r->body;
  EXPECT_EQ(entries(), 0);
}

TEST_F(StudioApi, BadUploadIsRefusedAndLeavesTheRepositoryUnchanged) {
  // Not a glb at all.
  std::string junk = "glTF this is not a binary glTF at all";
  auto r = client().Post("/api/upload?filename=junk.glb", junk, "application/octet-stream");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(json::parse(r->body).value("error", "").find("junk.glb"), std::string::npos) << r->body;
  // A type the loader does not read.
  r = client().Post("/api/upload?filename=notes.txt", std::string("hello"), "application/octet-stream");
  EXPECT_EQ(r->status, 415);
  // No file name, empty body, multipart without the field.
  r = client().Post("/api/upload", std::string("abc"), "application/octet-stream");
  EXPECT_EQ(r->status, 400);
  r = client().Post("/api/upload?filename=x.glb", std::string(), "application/octet-stream");
  EXPECT_EQ(r->status, 400);
  r = client().Post("/api/upload", httplib::MultipartFormDataItems{{"other", "x", "x.glb", ""}});
  EXPECT_EQ(r->status, 400);
  // Loads but has no volume to rig: a single triangle. Refused by ingest, inside the job.
  r = client().Post("/api/upload?filename=tri.off", std::string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                    "application/octet-stream");
  ASSERT_TRUE(r);
  if (r->status == 202) {
    const json job = wait_job(json::parse(r->body)["job"]);
    EXPECT_EQ(job["state"], "failed") << job.dump();
    EXPECT_FALSE(job["error"]["message"].get<std::string>().empty());
  } else {
    EXPECT_EQ(r->status, 400) << r->body;
  }
  EXPECT_EQ(entries(), 0);
  EXPECT_FALSE(fs::exists(repo_ / "junk.glb"));
  EXPECT_TRUE(fs::is_empty(repo_ / "studio" / "uploads"));
}

TEST_F(StudioApi, GoodUploadAppearsInTheRepositoryAndSurvivesARestart) {
  const fs::path src = kData / "rigged_figure" / "RiggedFigure.glb";
  auto r = upload(src);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = json::parse(r->body)["job"];
  const json job = wait_job(id);
  ASSERT_EQ(job["state"], "done") << job.dump();
  EXPECT_EQ(job["progress"], 1.0);
  EXPECT_EQ(job["result"]["status"], "added");

  const json repo = get_json("/api/repo");
  ASSERT_EQ(repo["count"], 1);
  const json& e = repo["entries"][0];
  EXPECT_EQ(e["name"], "RiggedFigure");
  EXPECT_EQ(e["class"], "humanoid");
  EXPECT_GT(e["parts"].size(), 4u);
  EXPECT_NE(std::find(e["labels"].begin(), e["labels"].end(), "head"), e["labels"].end());
  EXPECT_FALSE(e["symmetry"].is_null());
  EXPECT_EQ(e["clip_list"].size(), 1u);

  auto glb = client().Get("/api/repo/RiggedFigure.glb");
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->status, 200);
  EXPECT_EQ(glb->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_EQ(glb->body, read_all(repo_ / "RiggedFigure.glb"));
  // The same checks `chimera repo verify` makes: the studio wrote what `chimera ingest` writes.
  auto v = chimera::test::chimera_run({"repo", "verify", "--repo", repo_.string()});
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;

  // The same file again is recognised by its hash.
  r = upload(src);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["status"], "unchanged");

  auto s = client().Put("/api/session", R"({"selected": ["RiggedFigure"]})", "application/json");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->status, 200);
  start();
  EXPECT_EQ(get_json("/api/session")["selected"], json::array({"RiggedFigure"}));
  EXPECT_EQ(get_json("/api/jobs/" + id)["state"], "done");
  EXPECT_EQ(entries(), 1);

  // The index names the file, but a file replaced by a link to somewhere else is not served.
  fs::remove(repo_ / "RiggedFigure.glb");
  fs::create_symlink(dir_ / "outside" / "secret.txt", repo_ / "RiggedFigure.glb");
  auto leak = raw_get(server_->port(), "/api/repo/RiggedFigure.glb");
  EXPECT_EQ(leak.status, 403);
  EXPECT_EQ(leak.body.find("TOP-SECRET"), std::string::npos);
}

TEST_F(StudioApi, ConcurrentUploadsBothLand) {
  const fs::path a = kData / "rigged_figure" / "RiggedFigure.glb", b = kData / "cesium_man" / "CesiumMan.glb";
  std::string ida, idb, dup;
  std::thread ta([&] {
    auto r = upload(a);
    if (r && r->status == 202) ida = json::parse(r->body)["job"];
  });
  std::thread tb([&] {
    auto r = upload(b);
    if (r && r->status == 202) idb = json::parse(r->body)["job"];
  });
  // The same file as thread a, under another name, at the same time: one of the two must end
  // as "unchanged" (the hash is checked again under the repository lock).
  std::thread tc([&] {
    auto r = upload(a, "Copy.glb");
    if (r && r->status == 202) dup = json::parse(r->body)["job"];
    if (r && r->status == 200) dup = "unchanged";
  });
  ta.join();
  tb.join();
  tc.join();
  ASSERT_FALSE(ida.empty());
  ASSERT_FALSE(idb.empty());
  ASSERT_FALSE(dup.empty());
  EXPECT_EQ(wait_job(ida)["state"], "done");
  EXPECT_EQ(wait_job(idb)["state"], "done");
  if (dup != "unchanged") {
    const json j = wait_job(dup);
    EXPECT_EQ(j["state"], "done");
  }
  const json repo = get_json("/api/repo");
  ASSERT_EQ(repo["count"], 2) << repo.dump();
  auto v = chimera::test::chimera_run({"repo", "verify", "--repo", repo_.string()});
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
}

TEST_F(StudioApi, CancelStopsAJobBetweenSteps) {
  // snoutx10k's watertight repair takes seconds, so the second upload waits in the queue
  // (one worker) and the first is cancelled while it runs.
  const fs::path slow = kData / "snoutx10k" / "snoutx10k.iqm";
  auto r1 = upload(slow);
  ASSERT_TRUE(r1);
  ASSERT_EQ(r1->status, 202) << r1->body;
  auto r2 = upload(kData / "rigged_figure" / "RiggedFigure.glb");
  ASSERT_EQ(r2->status, 202) << r2->body;
  const std::string id1 = json::parse(r1->body)["job"], id2 = json::parse(r2->body)["job"];
  auto c2 = client().Post(("/api/jobs/" + id2 + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(c2);
  EXPECT_EQ(c2->status, 202);
  auto c1 = client().Post(("/api/jobs/" + id1 + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(c1);
  EXPECT_EQ(c1->status, 202) << c1->body;
  EXPECT_EQ(wait_job(id1)["state"], "cancelled");
  EXPECT_EQ(wait_job(id2)["state"], "cancelled");
  auto again = client().Post(("/api/jobs/" + id1 + "/cancel").c_str(), "", "application/json");
  EXPECT_EQ(again->status, 409);
  EXPECT_EQ(entries(), 0);
  EXPECT_TRUE(fs::is_empty(repo_ / "studio" / "uploads"));
}

// ---- evolution -------------------------------------------------------------------------------

namespace {

// Run directories of the studio's evolution, by name (temporary ones included).
std::set<std::string> run_dirs(const fs::path& repo) {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(repo / "studio" / "evolution" / "runs", ec))
    out.insert(e.path().filename().string());
  return out;
}

// Every file of a directory tree with its content, by relative path.
std::map<std::string, std::string> tree_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_all(e.path());
  return out;
}

}  // namespace

class StudioEvolution : public StudioApi {
 protected:
  void SetUp() override {
    StudioApi::SetUp();
    server_.reset();
    // Two small characters keep a generation at a few seconds.
    auto in = chimera::test::chimera_run({"ingest", "--quiet", "--repo", repo_.string(),
                                          (kData / "rigged_figure" / "RiggedFigure.glb").string(),
                                          (kData / "cesium_man" / "CesiumMan.glb").string()});
    ASSERT_EQ(in.exit_code, 0) << in.err;
    start({"--workers", "2"});
  }
  httplib::Result post(const std::string& path, const std::string& body, const char* method = "POST") {
    auto c = client();
    return std::string(method) == "PUT" ? c.Put(path.c_str(), body, "application/json")
                                        : c.Post(path.c_str(), body, "application/json");
  }
  // Starts an evolve job and waits for it; the job as it ended.
  json evolve(const std::string& body) {
    auto r = post("/api/evolve", body);
    if (!r || r->status != 202) return json{{"post_status", r ? r->status : -1}, {"body", r ? r->body : ""}};
    return wait_job(json::parse(r->body)["job"], 300);
  }
};

TEST_F(StudioEvolution, BadRequestsAreClientErrorsAndWriteNothing) {
  auto expect_status = [&](const std::string& body, int status, const std::string& what) {
    auto r = post("/api/evolve", body);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, status) << body << " -> " << r->body;
    const json j = json::parse(r->body, nullptr, false);
    EXPECT_TRUE(j.is_object() && j.value("error", "").find(what) != std::string::npos) << body << " -> " << r->body;
  };
  expect_status("{not json", 400, "not JSON");
  expect_status("[1, 2]", 400, "object");
  expect_status("{}", 400, "\"from\"");
  expect_status(R"({"from": ["CesiumMan"], "select": [1]})", 400, "\"from\"");
  expect_status(R"({"from": "CesiumMan"})", 400, "array");
  expect_status(R"({"from": [3]})", 400, "strings");
  expect_status(R"({"from": ["NoSuchThing"]})", 404, "NoSuchThing");
  expect_status(R"({"from": ["CesiumMan", "cesium_man"]})", 400, "twice");
  expect_status(R"({"from": ["CesiumMan"], "count": 0})", 400, "count");
  expect_status(R"({"from": ["CesiumMan"], "count": 49})", 400, "count");
  expect_status(R"({"from": ["CesiumMan"], "count": "12"})", 400, "count");
  expect_status(R"({"from": ["CesiumMan"], "generations": 0})", 400, "generations");
  expect_status(R"({"from": ["CesiumMan"], "seed": -1})", 400, "seed");
  expect_status(R"({"from": ["CesiumMan"], "colour": "red"})", 400, "colour");
  expect_status(R"({"select": [1]})", 409, "no evolution yet");
  expect_status(R"({"select": [1], "run": "../../etc"})", 400, "run");
  auto sel = post("/api/evolution/selection", R"({"selected": [1]})", "PUT");
  EXPECT_EQ(sel->status, 409) << sel->body;
  const json none = get_json("/api/evolution");
  EXPECT_TRUE(none["run"].is_null()) << none.dump();
  EXPECT_EQ(none["suggestions"].size(), 0u);
  auto del = client().Delete("/api/evolve");
  EXPECT_EQ(del->status, 405);
  EXPECT_EQ(del->get_header_value("Allow"), "POST");
  for (const char* target : {"/api/evolution/runs/zz/1.glb", "/api/evolution/runs/0123456789abcdef/1.glb",
                             "/api/evolution/runs/0123456789abcdef/state.json", "/api/evolution/runs/../1.glb",
                             "/api/evolution/runs/0123456789abcdef/%2e%2e%2fx.glb", "/api/evolution/nothing"})
    expect_refused(raw_get(server_->port(), target), target);
  EXPECT_TRUE(run_dirs(repo_).empty());
}

TEST_F(StudioEvolution, RunsLikeTheCliKeepsTheSelectionAndConcurrentContinuesCorruptNothing) {
  const json j = evolve(R"({"from": ["RiggedFigure", "cesium_man"], "count": 3, "seed": 5})");
  ASSERT_EQ(j.value("state", ""), "done") << j.dump();
  const std::string run = j["result"]["run"];
  json evo = get_json("/api/evolution");
  ASSERT_EQ(evo["run"], run) << evo.dump();
  EXPECT_EQ(evo["generation"], 1);
  ASSERT_EQ(evo["suggestions"].size(), 3u) << evo.dump();
  EXPECT_EQ(evo["shapes"].size(), 5u);  // two inputs and three suggestions
  ASSERT_EQ(evo["generations"].size(), 1u);
  EXPECT_GT(evo["generations"][0]["diversity"].get<double>(), 0.0);
  const fs::path run_dir = repo_ / "studio" / "evolution" / "runs" / run;

  // The same run as `chimera evolve` makes from the same entries and seed, file for file.
  const fs::path cli_out = dir_ / "cli_run";
  auto cli = chimera::test::chimera_run({"evolve", "--repo", repo_.string(), "--from", "RiggedFigure,CesiumMan",
                                         "--count", "3", "--seed", "5", "--out", cli_out.string()});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_TRUE(tree_files(cli_out) == tree_files(run_dir)) << "the studio's run differs from chimera evolve's";

  // Every suggestion is served read-only, the bytes of its file.
  for (const auto& s : evo["suggestions"]) {
    auto r = client().Get(s["glb"].get<std::string>().c_str());
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << s.dump();
    EXPECT_EQ(r->get_header_value("Content-Type"), "model/gltf-binary");
    EXPECT_EQ(r->body, read_all(run_dir / ("gen_1/" + s["name"].get<std::string>() + ".glb")));
    EXPECT_FALSE(s["tool"].get<std::string>().empty());
    EXPECT_GE(s["parents"].size(), 1u);
  }
  auto put = client().Put("/api/evolution/selection", R"({"selected": [4]})", "application/json");
  EXPECT_EQ(put->status, 200);
  put = client().Put("/api/evolution/selection", R"({"selected": [999]})", "application/json");
  EXPECT_EQ(put->status, 404) << put->body;
  auto bad = post("/api/evolve", R"({"select": [999]})");
  EXPECT_EQ(bad->status, 404) << bad->body;

  // The selection and the run survive a restart.
  const std::vector<int> picks = {evo["suggestions"][0]["id"].get<int>(), evo["suggestions"][1]["id"].get<int>()};
  put = client().Put("/api/evolution/selection", json{{"selected", picks}}.dump(), "application/json");
  ASSERT_EQ(put->status, 200) << put->body;
  start({"--workers", "2"});
  evo = get_json("/api/evolution");
  EXPECT_EQ(evo["run"], run);
  EXPECT_EQ(evo["selected"].get<std::vector<int>>(), picks);

  // Two tabs continue the same run at once (two workers, so the jobs really overlap): two runs of
  // their own, the same files (the same seed and picks), the base unchanged, no temporary left.
  const auto base_before = tree_files(run_dir);
  std::string ja, jb;
  const std::string body = json{{"select", picks}}.dump();
  std::thread ta([&] {
    auto r = post("/api/evolve", body);
    if (r && r->status == 202) ja = json::parse(r->body)["job"];
  });
  std::thread tb([&] {
    auto r = post("/api/evolve", body);
    if (r && r->status == 202) jb = json::parse(r->body)["job"];
  });
  ta.join();
  tb.join();
  ASSERT_FALSE(ja.empty());
  ASSERT_FALSE(jb.empty());
  const json da = wait_job(ja, 300), db = wait_job(jb, 300);
  ASSERT_EQ(da["state"], "done") << da.dump();
  ASSERT_EQ(db["state"], "done") << db.dump();
  const std::string ra = da["result"]["run"], rb = db["result"]["run"];
  EXPECT_NE(ra, rb);
  EXPECT_EQ(run_dirs(repo_), (std::set<std::string>{run, ra, rb}));
  EXPECT_TRUE(tree_files(run_dir) == base_before) << "the base run was written";
  const fs::path runs = repo_ / "studio" / "evolution" / "runs";
  auto fa = tree_files(runs / ra), fb = tree_files(runs / rb);
  EXPECT_TRUE(fa == fb) << "two continues of the same run with the same picks differ";
  EXPECT_TRUE(fa.count("gen_2/gallery.html"));
  evo = get_json("/api/evolution");
  EXPECT_TRUE(evo["run"] == ra || evo["run"] == rb) << evo.dump();
  EXPECT_EQ(evo["generation"], 2);
  ASSERT_EQ(evo["generations"].size(), 2u);
  EXPECT_EQ(evo["generations"][1]["selected_before"].get<std::vector<int>>(), picks);
  EXPECT_TRUE(evo["selected"].empty()) << "a new generation starts with no selection";
  int steered = 0;
  for (const auto& s : evo["suggestions"]) {
    EXPECT_EQ(s["generation"], 2);
    for (int p : s["parents"]) steered += p == picks[0] || p == picks[1];
  }
  EXPECT_GE(steered, 1) << evo.dump();
  // The studio's run is a `chimera evolve` run: the CLI continues it.
  auto cont = chimera::test::chimera_run({"evolve", "--continue", (runs / ra).string(), "--json"});
  EXPECT_EQ(cont.exit_code, 0) << cont.err;
}

TEST_F(StudioEvolution, CancelledEvolveWritesNothing) {
  const json first = evolve(R"({"from": ["RiggedFigure", "CesiumMan"], "count": 3})");
  ASSERT_EQ(first.value("state", ""), "done") << first.dump();
  const std::string run = first["result"]["run"];
  const auto before = run_dirs(repo_);
  for (const std::string body : {std::string(R"({"select": [3], "generations": 10})"),
                                 std::string(R"({"from": ["RiggedFigure", "CesiumMan"], "count": 6, "generations": 10})")}) {
    auto r = post("/api/evolve", body);
    ASSERT_EQ(r->status, 202) << r->body;
    const std::string id = json::parse(r->body)["job"];
    // Cancel while it runs, once a generation is under way.
    const auto t0 = std::chrono::steady_clock::now();
    while (get_json("/api/jobs/" + id).value("progress", 0.0) < 0.05 &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    auto c = client().Post(("/api/jobs/" + id + "/cancel").c_str(), "", "application/json");
    ASSERT_EQ(c->status, 202) << c->body;
    EXPECT_EQ(wait_job(id, 120)["state"], "cancelled") << body;
    EXPECT_EQ(run_dirs(repo_), before) << body;
    EXPECT_EQ(get_json("/api/evolution")["run"], run) << body;
  }
}
