// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's limits (docs/HARDENING.md), each against a real `chimera serve`: the JSON body size
// and depth limits in front of every JSON route, the bad-request corpus (tests/data/bad_api), the
// upload triangle cap, the job queue and time limit, the history bound, the token and the Host
// check off loopback, and what SIGTERM and SIGKILL leave behind. "Nothing changed" is measured as
// every file and directory under the repository, byte for byte, before and after.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <thread>

#include "../cli/process.hpp"
#include "studio_client.hpp"
#include "studio_server.hpp"

// Last: its system headers' macros clash with Eigen's templates (pulled in by the chimera headers).
#include <httplib.h>

using chimera::test::raw_get;
using chimera::test::raw_request;
using chimera::test::RawResponse;
using chimera::test::ScratchDir;
using chimera::test::StudioProcess;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using chimera::test::kData;
using chimera::test::kWeb;
const fs::path kBadApi = fs::path(CHIMERA_TEST_DIR) / "data" / "bad_api";
const fs::path kSlow = kData / "snoutx10k" / "snoutx10k.iqm";  // its ingest runs for seconds
const std::string kToken = "0123456789abcdef0123456789abcdef";

// Every file (its bytes) and directory under `dir`, by relative path.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    out[rel] = e.is_directory() ? "<dir>" : chimera::test::read_text(e.path());
  }
  return out;
}

// The first difference between two snapshots, for the failure message.
std::string first_change(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  for (const auto& [k, v] : a) {
    auto it = b.find(k);
    if (it == b.end()) return k + " removed";
    if (it->second != v) return k + " changed";
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) return k + " added";
  return "";
}

// "ROUTE--what.json" -> method and path.
std::pair<std::string, std::string> route_of(const std::string& file) {
  static const std::map<std::string, std::pair<std::string, std::string>> routes = {
      {"evolve", {"POST", "/api/evolve"}},     {"selection", {"PUT", "/api/evolution/selection"}},
      {"animate", {"POST", "/api/animate"}},   {"fabricate", {"POST", "/api/fabricate"}},
      {"session", {"PUT", "/api/session"}},    {"jobs", {"POST", "/api/jobs"}}};
  const auto at = file.find("--");
  if (at == std::string::npos) return {};
  auto it = routes.find(file.substr(0, at));
  return it == routes.end() ? std::pair<std::string, std::string>{} : it->second;
}

// Every JSON route of the API (docs/STUDIO.md).
const std::vector<std::pair<std::string, std::string>> kJsonRoutes = {
    {"POST", "/api/evolve"},  {"PUT", "/api/evolution/selection"}, {"POST", "/api/animate"},
    {"POST", "/api/fabricate"}, {"PUT", "/api/session"}, {"POST", "/api/jobs"},
    {"POST", "/api/jobs/0123456789abcdef/cancel"}};

// A 4xx with a one-line JSON {"error"}.
void expect_clean_refusal(const RawResponse& r, const std::string& what) {
  EXPECT_GE(r.status, 400) << what << ": " << r.body.substr(0, 200);
  EXPECT_LT(r.status, 500) << what << ": " << r.body.substr(0, 200);
  const json j = json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.is_object() && j.contains("error") && j["error"].is_string()) << what << ": " << r.body.substr(0, 200);
  EXPECT_EQ(j["error"].get<std::string>().find('\n'), std::string::npos) << what;
  EXPECT_EQ(r.body.find("root:"), std::string::npos) << what;
}

std::string error_of(const RawResponse& r) { return json::parse(r.body, nullptr, false).value("error", std::string()); }

class StudioLimits : public ::testing::Test {
 protected:
  // One repository with one entry (RiggedFigure), ingested by the CLI once per suite and copied
  // into each test's own temporary directory.
  static void SetUpTestSuite() {
    suite_ = std::make_unique<ScratchDir>();
    const auto r = chimera::test::chimera_run({"ingest", (kData / "rigged_figure" / "RiggedFigure.glb").string(),
                                               "--repo", (*suite_ / "repo").string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { suite_.reset(); }

  void SetUp() override {
    if (!fs::exists(kWeb / "node_modules" / "three" / "build" / "three.module.js"))
      GTEST_FAIL() << "web/node_modules/three is missing: run scripts/bootstrap (npm ci in web/)";
    ASSERT_TRUE(suite_ && fs::is_directory(*suite_ / "repo"));
    repo_ = dir_ / "repo";
    fs::copy(*suite_ / "repo", repo_, fs::copy_options::recursive);
  }
  void start(std::vector<std::string> extra = {}) {
    server_.reset();
    server_ = std::make_unique<StudioProcess>(repo_, kWeb, extra);
    ASSERT_TRUE(server_->ok()) << "chimera serve did not start";
  }
  int port() const { return server_->port(); }
  httplib::Client client() const { return chimera::test::studio_client(port(), 60); }
  json get_json(const std::string& path) { return chimera::test::studio_get_json(port(), path); }
  json wait_job(const std::string& id, double timeout_s = 120) {
    return chimera::test::studio_wait_job(port(), id, timeout_s);
  }
  // Polls until the job has left the queue (it runs, or has already ended).
  bool wait_running(const std::string& id) {
    for (int i = 0; i < 600 * chimera::test::kSlowdown; ++i) {
      const json j = get_json("/api/jobs/" + id);
      if (j.is_object() && j["state"] != "queued") return j["state"] == "running";
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  // A raw-body upload; the job id, or "" (with the status in *status).
  std::string upload(const fs::path& file, int* status = nullptr, const std::string& query = "") {
    auto r = client().Post(("/api/upload?filename=" + file.filename().string() + query).c_str(),
                           chimera::test::read_text(file), "application/octet-stream");
    if (status) *status = r ? r->status : -1;
    if (!r || r->status != 202) return "";
    return json::parse(r->body).value("job", "");
  }
  std::set<std::string> uploads() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(repo_ / "studio" / "uploads")) out.insert(e.path().filename().string());
    return out;
  }
  int entries() {
    const json j = get_json("/api/repo");
    return j.is_object() ? j.value("count", -1) : -1;
  }
  void expect_repo_valid() {
    const auto v = chimera::test::chimera_run({"repo", "verify", "--repo", repo_.string()});
    EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  }

  static std::unique_ptr<ScratchDir> suite_;
  ScratchDir dir_;
  fs::path repo_;
  std::unique_ptr<StudioProcess> server_;
};

std::unique_ptr<ScratchDir> StudioLimits::suite_;

}  // namespace

TEST_F(StudioLimits, HugeAndDeepJsonBodiesAreRefusedOnEveryRouteAndChangeNothing) {
  start();
  const auto before = snapshot(repo_);
  const std::string mib = "{\"pad\":\"" + std::string((1u << 20) - 10, 'x') + "\"}";
  ASSERT_EQ(mib.size(), 1u << 20);
  const std::string deep = "{\"a\":" + std::string(199, '[') + std::string(199, ']') + "}";
  for (const auto& [method, path] : kJsonRoutes) {
    const RawResponse big = raw_request(port(), method, path, mib, "Content-Type: application/json\r\n");
    EXPECT_EQ(big.status, 413) << method << " " << path << ": " << big.body.substr(0, 200);
    EXPECT_NE(error_of(big).find("1048576 bytes exceeds the limit of 65536"), std::string::npos) << big.body;
    const RawResponse d = raw_request(port(), method, path, deep, "Content-Type: application/json\r\n");
    EXPECT_EQ(d.status, 400) << method << " " << path << ": " << d.body.substr(0, 200);
    EXPECT_NE(error_of(d).find("deeper than 16 levels"), std::string::npos) << d.body;
  }
  EXPECT_EQ(first_change(before, snapshot(repo_)), "");
  // At the limits the gate lets a body through to the route, which answers for itself: a body of
  // exactly 64 KiB and one 16 levels deep reach POST /api/jobs and get its "unknown job kind".
  std::string at_size = "{\"kind\":\"nope\",\"pad\":\"\"}";
  at_size.insert(at_size.size() - 2, std::string(65536 - at_size.size(), 'y'));
  ASSERT_EQ(at_size.size(), 65536u);
  const std::string at_depth = "{\"kind\":\"nope\",\"a\":" + std::string(15, '[') + std::string(15, ']') + "}";
  for (const std::string& body : {at_size, at_depth}) {
    const RawResponse r = raw_request(port(), "POST", "/api/jobs", body, "Content-Type: application/json\r\n");
    EXPECT_EQ(r.status, 400);
    EXPECT_NE(error_of(r).find("unknown job kind"), std::string::npos) << r.body.substr(0, 200);
  }
  EXPECT_EQ(entries(), 1);
  EXPECT_EQ(first_change(before, snapshot(repo_)), "");
}

TEST_F(StudioLimits, EveryApiRequestIsRefusedCleanly) {
  start();
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kBadApi))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 30u) << "the bad API corpus in " << kBadApi << " lost its files";
  std::set<std::string> routes;
  const auto before = snapshot(repo_);
  for (const auto& f : files) {
    const auto [method, path] = route_of(f.filename().string());
    ASSERT_FALSE(path.empty()) << f.filename() << ": not named ROUTE--what.json (README.txt)";
    routes.insert(path);
    const RawResponse r =
        raw_request(port(), method, path, chimera::test::read_text(f), "Content-Type: application/json\r\n");
    expect_clean_refusal(r, f.filename().string());
    const std::string name = f.filename().string();
    if (name.find("--huge") != std::string::npos) EXPECT_EQ(r.status, 413) << name;
    if (name.find("--deep") != std::string::npos) EXPECT_EQ(r.status, 400) << name;
    if (name.find("unknown_entry") != std::string::npos) EXPECT_EQ(r.status, 404) << name << ": " << r.body;
    EXPECT_EQ(first_change(before, snapshot(repo_)), "") << name;
  }
  EXPECT_EQ(routes.size(), 6u) << "every JSON route gets bad bodies";
  EXPECT_TRUE(get_json("/api/jobs")["jobs"].empty()) << "a refused request queued a job";
  EXPECT_EQ(entries(), 1);
}

TEST_F(StudioLimits, UploadOverTheTriangleCapIsRefusedAndChangesNothing) {
  start({"--max-triangles", "30000"});
  const fs::path man = kData / "man" / "man.off";  // 34986 triangles
  const auto before = snapshot(repo_);
  for (const std::string query : {"", "&defer=1"}) {
    auto r = client().Post(("/api/upload?filename=man.off" + query).c_str(), chimera::test::read_text(man),
                           "application/octet-stream");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413) << r->body;
    const std::string msg = json::parse(r->body, nullptr, false).value("error", "");
    EXPECT_NE(msg.find("34986 triangles exceed the ingest limit of 30000"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--max-triangles"), std::string::npos) << msg;
  }
  EXPECT_EQ(first_change(before, snapshot(repo_)), "");
  EXPECT_TRUE(uploads().empty());
  // The cap refused it, not the file: under the default cap the same upload is taken.
  start();
  int status = 0;
  upload(man, &status, "&defer=1");
  EXPECT_EQ(status, 201);
  EXPECT_EQ(uploads().size(), 1u);
}

TEST_F(StudioLimits, QueueLimitAnswers429AndStoresNothing) {
  start({"--max-queued", "1", "--workers", "1"});
  const std::string a = upload(kSlow);
  ASSERT_FALSE(a.empty());
  ASSERT_TRUE(wait_running(a)) << get_json("/api/jobs/" + a).dump();
  int status = 0;
  const std::string b = upload(kData / "man" / "man.off", &status);
  ASSERT_EQ(status, 202);
  const auto stored = uploads();
  ASSERT_EQ(stored.size(), 2u);
  upload(kData / "fox" / "Fox.glb", &status);
  EXPECT_EQ(status, 429);
  EXPECT_EQ(uploads(), stored) << "a refused upload was kept";
  // A deferred upload is stored, but queuing its ingest is refused and leaves it unclaimed.
  auto d = client().Post("/api/upload?filename=Fox.glb&defer=1", chimera::test::read_text(kData / "fox" / "Fox.glb"),
                         "application/octet-stream");
  ASSERT_TRUE(d);
  ASSERT_EQ(d->status, 201) << d->body;
  const std::string token = json::parse(d->body)["upload"];
  const std::string claim = json{{"kind", "ingest"}, {"upload", token}}.dump();
  auto q = client().Post("/api/jobs", claim, "application/json");
  ASSERT_TRUE(q);
  EXPECT_EQ(q->status, 429) << q->body;
  EXPECT_NE(json::parse(q->body).value("error", "").find("--max-queued"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(repo_ / "studio" / "uploads" / token));
  EXPECT_EQ(get_json("/api/jobs")["jobs"].size(), 2u);
  // Once the queue has room the same request is taken.
  ASSERT_EQ(client().Post(("/api/jobs/" + b + "/cancel").c_str(), "", "application/json")->status, 202);
  q = client().Post("/api/jobs", claim, "application/json");
  ASSERT_TRUE(q);
  EXPECT_EQ(q->status, 202) << q->body;
  // The queued one first: cancelled before the worker can reach it (cancelling the running one
  // first let the worker start the queued Fox and, on a loaded machine, finish it).
  for (const std::string& id : {json::parse(q->body).value("job", std::string()), a}) {
    client().Post(("/api/jobs/" + id + "/cancel").c_str(), "", "application/json");
    EXPECT_EQ(wait_job(id)["state"], "cancelled");
  }
  EXPECT_TRUE(uploads().empty());
  EXPECT_EQ(entries(), 1);
}

TEST_F(StudioLimits, JobTimeLimitStopsASlowJobAndRemovesItsFiles) {
  start({"--job-timeout", "1"});
  const std::string id = upload(kSlow);
  ASSERT_FALSE(id.empty());
  const json j = wait_job(id);
  EXPECT_EQ(j["state"], "failed") << j.dump();
  ASSERT_TRUE(j["error"].is_object()) << j.dump();
  EXPECT_EQ(j["error"]["kind"], "timeout") << j.dump();
  EXPECT_NE(j["error"]["message"].get<std::string>().find("time limit of 1 s"), std::string::npos) << j.dump();
  EXPECT_GE(j["ended"].get<double>() - j["started"].get<double>(), 1.0) << j.dump();
  EXPECT_TRUE(uploads().empty());
  EXPECT_EQ(entries(), 1);
  // It is the limit that stopped it: the same upload without one is ingested.
  start({"--job-timeout", "0"});
  const std::string again = upload(kSlow);
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(wait_job(again, 300)["state"], "done");
  EXPECT_EQ(entries(), 2);
}

TEST_F(StudioLimits, NonLoopbackAddressNeedsAToken) {
  const fs::path fresh = dir_ / "fresh";
  const auto r = chimera::test::chimera_run(
      {"serve", "--repo", fresh.string(), "--host", "0.0.0.0", "--port", "0", "--web", kWeb.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const auto lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("chimera: error: 0.0.0.0: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("--token"), std::string::npos) << lines[0];
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(fresh)) << "a refused serve created the repository";
}

TEST_F(StudioLimits, WithATokenEveryApiRequestNeedsIt) {
  start({"--host", "0.0.0.0", "--token", kToken});
  const std::string p = std::to_string(port());
  const auto before = snapshot(repo_);
  EXPECT_EQ(raw_get(port(), "/api/repo").status, 401);
  EXPECT_EQ(raw_get(port(), "/api/repo", "Authorization: Bearer " + kToken.substr(1) + "0\r\n").status, 401);
  EXPECT_EQ(raw_request(port(), "POST", "/api/upload?filename=Fox.glb", chimera::test::read_text(kData / "fox" / "Fox.glb"))
                .status,
            401);
  EXPECT_EQ(raw_request(port(), "PUT", "/api/session", R"({"selected": ["RiggedFigure"]})").status, 401);
  EXPECT_EQ(first_change(before, snapshot(repo_)), "");
  const RawResponse ok = raw_get(port(), "/api/repo", "Authorization: Bearer " + kToken + "\r\n");
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(json::parse(ok.body, nullptr, false).value("count", -1), 1);
  // The page is public; opened with the token it sets the cookie its own requests then carry.
  EXPECT_EQ(raw_get(port(), "/").status, 200);
  const RawResponse page = raw_get(port(), "/?token=" + kToken);
  EXPECT_NE(page.head.find("Set-Cookie: chimera_token_" + p + "=" + kToken), std::string::npos) << page.head;
  EXPECT_EQ(raw_get(port(), "/").head.find("Set-Cookie"), std::string::npos);
  EXPECT_EQ(raw_get(port(), "/api/repo", "Cookie: a=1; chimera_token_" + p + "=" + kToken + "\r\n").status, 200);
  // The token does not replace the Host and Origin checks.
  const std::string auth = "Authorization: Bearer " + kToken + "\r\n";
  EXPECT_EQ(raw_get(port(), "/api/repo", auth, "evil.example:" + p).status, 403);
  EXPECT_EQ(raw_request(port(), "PUT", "/api/session", R"({"selected": []})", auth + "Origin: http://evil.example\r\n")
                .status,
            403);
  EXPECT_EQ(first_change(before, snapshot(repo_)), "");
}

TEST_F(StudioLimits, TokenAutoIsGeneratedAndPrinted) {
  start({"--token", "auto"});
  const json line = json::parse(server_->listening_line(), nullptr, false);
  ASSERT_TRUE(line.is_object()) << server_->listening_line();
  const std::string token = line.value("token", "");
  EXPECT_TRUE(std::regex_match(token, std::regex("[0-9a-f]{32}"))) << token;
  EXPECT_NE(line.value("url", "").find("/?token=" + token), std::string::npos) << line.dump();
  EXPECT_EQ(raw_get(port(), "/api/status").status, 401);
  EXPECT_EQ(raw_get(port(), "/api/status", "Authorization: Bearer " + token + "\r\n").status, 200);
}

TEST_F(StudioLimits, HostIsCheckedOnLoopbackToo) {
  start();
  EXPECT_EQ(raw_get(port(), "/api/repo", "", "-").status, 403);  // no Host at all
  EXPECT_EQ(raw_get(port(), "/api/repo", "", "evil.example:" + std::to_string(port())).status, 403);
  EXPECT_EQ(raw_get(port(), "/api/repo", "", "127.0.0.1:" + std::to_string(port() + 1)).status, 403);
  EXPECT_EQ(raw_get(port(), "/api/repo", "", "LOCALHOST:" + std::to_string(port())).status, 200);
}

TEST_F(StudioLimits, SigtermWithAJobRunningExitsWithinFiveSeconds) {
  start();
  const std::string id = upload(kSlow);
  ASSERT_FALSE(id.empty());
  ASSERT_TRUE(wait_running(id));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // inside a step
  const auto t0 = std::chrono::steady_clock::now();
  const int code = server_->stop();  // SIGTERM; SIGKILL after 5 s
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 0);
  EXPECT_LT(seconds, 5.0);
  std::printf("SIGTERM with a job running: exit %d after %.2f s\n", code, seconds);
  EXPECT_TRUE(uploads().empty());
  expect_repo_valid();
  start();
  const std::string state = get_json("/api/jobs/" + id)["state"];
  EXPECT_TRUE(state == "cancelled" || state == "interrupted") << state;
  EXPECT_EQ(entries(), 1);
}

TEST_F(StudioLimits, SigkillMidJobRestartsWithTheJobInterrupted) {
  start();
  const std::string id = upload(kSlow);
  ASSERT_FALSE(id.empty());
  ASSERT_TRUE(wait_running(id));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  server_->kill_hard();
  EXPECT_FALSE(uploads().empty()) << "the killed job's upload should still be there before the restart";
  start();
  const json j = get_json("/api/jobs/" + id);
  EXPECT_EQ(j["state"], "interrupted") << j.dump();
  EXPECT_TRUE(uploads().empty());
  EXPECT_EQ(entries(), 1);
  server_->stop();
  expect_repo_valid();
}

TEST_F(StudioLimits, FinishedJobsOlderThanKeepHoursGoWithTheirFiles) {
  start();
  auto r = client().Post("/api/animate", R"({"name": "RiggedFigure", "mode": "survey"})", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = json::parse(r->body)["job"];
  ASSERT_EQ(wait_job(id)["state"], "done");
  const fs::path out = repo_ / "studio" / "animation" / id;
  ASSERT_TRUE(fs::is_directory(out));
  ASSERT_TRUE(fs::exists(repo_ / "studio" / "jobs" / (id + ".json")));
  // Kept across a restart within the limit...
  start({"--keep-hours", "24"});
  EXPECT_EQ(get_json("/api/jobs/" + id)["state"], "done");
  EXPECT_TRUE(fs::is_directory(out));
  // ...and removed once older than it (0.0002 h = 0.72 s), the repository entry untouched.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  start({"--keep-hours", "0.0002"});
  EXPECT_EQ(raw_get(port(), "/api/jobs/" + id).status, 404);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(repo_ / "studio" / "jobs" / (id + ".json")));
  EXPECT_EQ(entries(), 1);
}
