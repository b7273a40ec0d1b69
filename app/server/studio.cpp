// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's HTTP layer. Routing is done here rather than by httplib's regex table so that
// every unknown path and wrong method gets the same JSON error, and every path goes through one
// traversal check before anything touches the file system.
#include "studio.hpp"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <random>
#include <algorithm>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "chimera/core/file.hpp"
#include "chimera/core/hash.hpp"
#include "chimera/io/json_body.hpp"
#include "chimera/io/load.hpp"
#include "chimera/repo/repository.hpp"
#include "animate_api.hpp"
#include "fabricate_job.hpp"
#include "evolve_api.hpp"
#include "ingest_job.hpp"
#include "jobs.hpp"
#include "request_gate.hpp"
#include "safe_path.hpp"
#include "session_api.hpp"

// Last: it pulls in system headers whose macros break Eigen's templates when included before them.
#include <httplib.h>

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path find_web_dir(const std::string& given, const fs::path& exe) {
  std::error_code ec;
  auto ok = [&](const fs::path& d) { return !d.empty() && fs::is_regular_file(d / "index.html", ec); };
  if (!given.empty()) return ok(given) ? fs::path(given) : fs::path();
#ifdef CHIMERA_WEB_DIR
  if (ok(CHIMERA_WEB_DIR)) return CHIMERA_WEB_DIR;
#endif
  const fs::path dir = exe.parent_path();
  for (const fs::path& d : {dir / "web", dir / ".." / "share" / "chimera" / "web"})
    if (ok(d)) return d;
  return {};
}

namespace {

using api::random_token;

json symmetry_json(const std::optional<SymmetryPlane>& s) {
  if (!s) return nullptr;
  return {{"normal", {s->normal.x(), s->normal.y(), s->normal.z()}}, {"offset", s->offset}, {"error", s->error}};
}

struct Studio {
  StudioOptions opt;
  fs::path repo_dir, web_dir, three_dir, studio_dir, uploads_dir;
  int port = 0;
  std::unique_ptr<RequestGate> gate;

  // One Repository shared by all requests: opening one per request would run open()'s cleanup
  // of temporary files while another request's add() is writing one.
  std::mutex repo_mu;
  std::optional<repo::Repository> repository;

  std::unique_ptr<SessionApi> session;
  std::mutex cache_mu;
  std::map<std::string, std::pair<std::string, json>> model_cache;  // name -> (glb hash, labels/clips)
  std::unique_ptr<EvolutionApi> evolution;  // before jobs: its jobs use it until jobs is gone
  std::unique_ptr<AnimateApi> animate;
  std::unique_ptr<JobManager> jobs;

  // ---- responses -------------------------------------------------------------------------
  static void send_json(httplib::Response& res, int status, const json& body) {
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    res.set_content(body.dump(), "application/json");
  }
  static void send_error(httplib::Response& res, int status, const std::string& message) {
    send_json(res, status, {{"error", message}, {"status", status}});
  }
  static void send_error(httplib::Response& res, const Error& e) {
    send_error(res, e.kind == ErrorKind::BadInput ? 400 : 500, e.what());
  }

  void send_reply(httplib::Response& res, const ApiReply& r) {
    if (!r.allow.empty()) res.set_header("Allow", r.allow);
    if (r.file.empty()) return send_json(res, r.status, r.body);
    auto bytes = read_file_bytes(r.file);
    if (!bytes) return send_error(res, 404, r.file.filename().string() + ": cannot read the file");
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(bytes->begin(), bytes->end()), content_type(r.file));
  }

  // ---- repository ------------------------------------------------------------------------
  // Joint labels and clips are in the glb, not the index; read once per file version.
  json model_summary(const repo::EntryRecord& rec) {
    {
      std::lock_guard<std::mutex> lock(cache_mu);
      auto it = model_cache.find(rec.name);
      if (it != model_cache.end() && it->second.first == rec.glb_hash) return it->second.second;
    }
    json s = {{"labels", json::array()}, {"clip_list", json::array()}};
    Result<RiggedModel> m = repository->load(rec.name);
    if (m) {
      std::set<std::string> labels;
      for (const Joint& j : m->skeleton.joints)
        if (!j.label.empty()) labels.insert(j.label);
      s["labels"] = labels;
      for (const Clip& c : m->clips) s["clip_list"].push_back({{"name", c.name}, {"duration", c.duration()}});
    } else {
      s["load_error"] = m.error().what();
    }
    std::lock_guard<std::mutex> lock(cache_mu);
    model_cache[rec.name] = {rec.glb_hash, s};
    return s;
  }

  json entry_json(const repo::EntryRecord& rec, bool detail) {
    json parts = json::array();
    for (const auto& p : rec.parts)
      parts.push_back({{"label", p.label}, {"joints", p.joint_chain}, {"loops", p.loop_sizes},
                       {"area", p.area}, {"volume", p.volume}});
    json e = {{"name", rec.name},
              {"class", rec.character_class},
              {"source", fs::path(rec.source_file).filename().string()},
              {"vertices", rec.vertices},
              {"triangles", rec.triangles},
              {"joints", rec.joints},
              {"clips", rec.clips},
              {"unit_scale", rec.unit_scale},
              {"ingest_seconds", rec.ingest_seconds},
              {"symmetry", symmetry_json(rec.symmetry)},
              {"parts", parts},
              {"glb", "/api/repo/" + rec.name + ".glb"},
              {"glb_hash", rec.glb_hash}};
    json s = model_summary(rec);
    e["labels"] = s["labels"];
    e["clip_list"] = s["clip_list"];
    if (s.contains("load_error")) e["load_error"] = s["load_error"];
    if (detail) {
      e["report"] = json::parse(rec.report_json, nullptr, false);
      e["timings"] = json::parse(rec.timings_json, nullptr, false);
    }
    return e;
  }

  void get_repo(httplib::Response& res) {
    std::lock_guard<std::mutex> lock(repo_mu);
    auto list = repository->list();
    if (!list) return send_error(res, list.error());
    json entries = json::array();
    for (const auto& rec : *list) entries.push_back(entry_json(rec, false));
    send_json(res, 200, {{"entries", entries}, {"count", entries.size()}});
  }

  void get_entry(const httplib::Request& req, httplib::Response& res, const std::string& leaf) {
    const bool glb = leaf.size() > 4 && leaf.compare(leaf.size() - 4, 4, ".glb") == 0;
    const std::string name = glb ? leaf.substr(0, leaf.size() - 4) : leaf;
    if (!repo::Repository::valid_name(name)) return send_error(res, 400, "invalid entry name '" + name + "'");
    std::unique_lock<std::mutex> lock(repo_mu);
    auto rec = repository->find(name);
    if (!rec) return send_error(res, rec.error());
    if (!*rec) return send_error(res, 404, "no entry '" + name + "' in the repository");
    if (!glb) return send_json(res, 200, entry_json(**rec, true));
    // The index names the file, but the file itself may have been replaced by a link elsewhere.
    PathCheck pc = resolve_under(repo_dir, req.target, name + ".glb");
    lock.unlock();
    if (pc.status != 200) return send_error(res, pc.status, name + ".glb: " + pc.message);
    auto bytes = read_file_bytes(pc.file);
    if (!bytes) return send_error(res, 404, name + ".glb: cannot read the file");
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(bytes->begin(), bytes->end()), "model/gltf-binary");
  }

  // ---- jobs ------------------------------------------------------------------------------
  // Queues the ingest of a claimed upload (DIR/studio/uploads/job-TOKEN/), which the job removes
  // however it ends; nullopt when the queue is full (the caller still owns the upload).
  std::optional<std::string> submit_ingest(const std::string& token, const std::string& filename,
                                           const std::string& name, std::optional<CharacterClass> cls) {
    const fs::path file = uploads_dir / ("job-" + token) / filename;
    json params = {{"upload", token}, {"file", filename}};
    if (!name.empty()) params["name"] = name;
    if (cls) params["class"] = to_string(*cls);
    const long cap = opt.max_triangles;
    JobFn fn = [this, file, filename, name, cls, cap](const JobContext& ctx) -> Result<json> {
      return ingest_upload(ctx, file, filename, name, cls, cap, repo_mu, *repository);
    };
    const std::string temp = "uploads/job-" + token;
    return jobs->submit("ingest", params, fn, {}, [temp](const std::string&) { return JobPaths{{temp}, {}}; });
  }

  // The uploaded file's client-given name and bytes, from multipart (field "file") or a raw body
  // with ?filename=; false after answering 400 when either is missing.
  bool upload_body(const httplib::Request& req, httplib::Response& res, std::string& given, std::string& content) {
    if (req.is_multipart_form_data()) {
      if (!req.has_file("file")) return send_error(res, 400, "multipart upload needs a \"file\" field"), false;
      const auto f = req.get_file_value("file");
      given = f.filename;
      content = f.content;
    } else {
      given = req.get_param_value("filename");
      content = req.body;
    }
    if (given.empty()) return send_error(res, 400, "upload needs a file name (multipart \"file\" field or ?filename=)"), false;
    return true;
  }

  // POST /api/upload: multipart (field "file") or a raw body with ?filename=. Optional ?name=,
  // ?class=, and ?defer=1 to store and validate without starting the ingest.
  void post_upload(const httplib::Request& req, httplib::Response& res) {
    std::string given, content;
    if (!upload_body(req, res, given, content)) return;
    const std::string filename = sanitize_filename(given);
    const std::string ext = lower_extension(filename);
    if (filename.empty() || !kUploadFormats.count(ext))
      return send_error(res, 415, given + ": unsupported file type (upload one of glb, gltf, iqm, off, obj, fbx, dae, ply, stl, x)");
    if (content.empty()) return send_error(res, 400, given + ": empty upload");
    const std::string name = req.get_param_value("name");
    if (!name.empty() && !repo::Repository::valid_name(name))
      return send_error(res, 400, "invalid entry name '" + name + "' (use letters, digits, '_', '-', '.'; at most 64)");
    auto cls = class_param(req.get_param_value("class"));
    if (!cls) return send_error(res, cls.error());

    const std::string token = random_token();
    const bool defer = req.get_param_value("defer") == "1";
    // An upload that is ingested at once is stored under the name POST /api/jobs claims
    // deferred ones with, so that it cannot be claimed a second time.
    const fs::path dir = uploads_dir / (defer ? token : "job-" + token), file = dir / filename;
    std::error_code ec;
    fs::create_directories(dir, ec);
    auto drop = [&] { fs::remove_all(dir, ec); };
    if (Status s = write_file_atomic(file, content); !s) {
      drop();
      return send_error(res, 500, "cannot store the upload: " + s.error().message);
    }
    // The loader's validation runs here, so a file that is not a character is refused at once
    // with the loader's message; the slow steps run in the job.
    auto model = io::load_model(file);
    if (!model) {
      drop();
      return send_error(res, 400, filename + ": " + model.error().message);
    }
    if (auto over = over_triangle_cap(*model, opt.max_triangles, filename)) {
      drop();
      return send_error(res, 413, over->what());
    }
    auto hash = sha256_files(io::input_files(file));
    if (hash) {
      std::lock_guard<std::mutex> lock(repo_mu);
      auto known = repository->find_by_source_hash(*hash);
      if (known && *known) {
        drop();
        return send_json(res, 200, {{"status", "unchanged"}, {"name", (*known)->name}, {"file", filename}});
      }
    }
    json out = {{"upload", token}, {"file", filename}, {"bytes", content.size()},
                {"vertices", model->mesh.num_vertices()}, {"joints", model->skeleton.size()}};
    if (defer) return send_json(res, 201, out);
    const auto id = submit_ingest(token, filename, name, *cls);
    if (!id) {
      drop();
      return send_error(res, 429, api::kQueueFull);
    }
    out["job"] = *id;
    out["url"] = "/api/jobs/" + *id;
    send_json(res, 202, out);
  }

  void post_job(const json& body, httplib::Response& res) {
    if (!body.is_object()) return send_error(res, 400, "bad JSON: the body must be a JSON object");
    if (!body.contains("kind") || !body["kind"].is_string()) return send_error(res, 400, "job needs \"kind\": a string");
    const std::string kind = body["kind"];
    if (kind != "ingest") return send_error(res, 400, "unknown job kind '" + kind + "' (this build runs: ingest)");
    if (!body.contains("upload") || !body["upload"].is_string() || !JobManager::valid_id(body["upload"]))
      return send_error(res, 400, "ingest job needs \"upload\": the token POST /api/upload?defer=1 returned");
    const std::string token = body["upload"];
    std::error_code ec;
    std::string filename;
    for (const auto& e : fs::directory_iterator(uploads_dir / token, ec))
      if (e.is_regular_file(ec) && e.path().filename().string().front() != '.') filename = e.path().filename().string();
    if (filename.empty()) return send_error(res, 404, "no stored upload '" + token + "'");
    std::string name;
    if (body.contains("name")) {
      if (!body["name"].is_string() || !repo::Repository::valid_name(body["name"]))
        return send_error(res, 400, "\"name\" is not a valid entry name");
      name = body["name"];
    }
    auto cls = class_param(body.contains("class") && body["class"].is_string() ? body["class"].get<std::string>() : "");
    if (!cls) return send_error(res, cls.error());
    // Claim the upload (a rename is atomic) so that two requests cannot start two jobs on one file.
    const fs::path dir = uploads_dir / ("job-" + token);
    fs::rename(uploads_dir / token, dir, ec);
    if (ec) return send_error(res, 409, "upload '" + token + "' is already being ingested");
    const auto id = submit_ingest(token, filename, name, *cls);
    if (!id) {
      fs::rename(dir, uploads_dir / token, ec);  // unclaimed again: the same request may be retried
      return send_error(res, 429, api::kQueueFull);
    }
    send_json(res, 202, {{"job", *id}, {"url", "/api/jobs/" + *id}});
  }

  // POST /api/bvh: a motion for the creature view, multipart (field "file") or a raw body with
  // ?filename=; the same size limit as every upload, checked by AnimateApi with io::load_model.
  void post_bvh(const httplib::Request& req, httplib::Response& res) {
    std::string given, content;
    if (!upload_body(req, res, given, content)) return;
    send_reply(res, animate->upload_bvh(sanitize_filename(given), given, content));
  }

  // ---- fabrication -------------------------------------------------------------------------
  // POST /api/fabricate: checked here against the entry's model, run as a "fabricate" job whose
  // files go to DIR/studio/fabrication/ID/.
  void post_fabricate(const httplib::Request& req, const json& body, httplib::Response& res) {
    if (!body.is_object() || !body.contains("name") || !body["name"].is_string() || !repo::Repository::valid_name(body["name"]))
      return send_error(res, 400, "fabricate needs \"name\": a repository entry");
    const std::string name = body["name"];
    std::unique_lock<std::mutex> lock(repo_mu);
    auto rec = repository->find(name);
    if (!rec) return send_error(res, rec.error());
    if (!*rec) return send_error(res, 404, "no entry '" + name + "' in the repository");
    PathCheck pc = resolve_under(repo_dir, req.target, name + ".glb");
    auto model = repository->load(name);
    lock.unlock();
    if (pc.status != 200) return send_error(res, pc.status, name + ".glb: " + pc.message);
    if (!model) return send_error(res, model.error());
    if (!model->rigged()) return send_error(res, 400, name + ": the entry has no skeleton to fabricate joints from");
    auto rq = parse_fabricate_request(body, *model);
    if (!rq) return send_error(res, 400, name + ": " + rq.error().message);
    // The job learns its id (its output directory) once submit returns it.
    auto id_promise = std::make_shared<std::promise<std::string>>();
    std::shared_future<std::string> id_future = id_promise->get_future().share();
    auto m = std::make_shared<RiggedModel>(std::move(*model));
    auto r = std::make_shared<FabricateRequest>(std::move(*rq));
    const fs::path glb = pc.file, root = studio_dir / "fabrication";
    const auto id = jobs->submit(
        "fabricate", r->params,
        [m, r, glb, root, id_future](const JobContext& ctx) {
          const std::string jid = id_future.get();
          return run_fabricate_job(ctx, *m, *r, glb, root / jid, "/api/fabrication/" + jid + "/");
        },
        {}, [](const std::string& jid) { return JobPaths{{}, {"fabrication/" + jid}}; });
    if (!id) return send_error(res, 429, api::kQueueFull);
    id_promise->set_value(*id);
    send_json(res, 202, {{"job", *id}, {"url", "/api/jobs/" + *id}});
  }

  // GET /api/fabrication/ID/FILE: the files a fabricate job wrote, through the traversal checks.
  void get_fabrication_file(const httplib::Request& req, httplib::Response& res, const std::vector<std::string>& seg) {
    const std::string& id = seg[2];
    if (!JobManager::valid_id(id)) return send_error(res, 404, "no fabrication '" + id + "'");
    std::string rel;
    for (size_t i = 3; i < seg.size(); ++i) rel += (i > 3 ? "/" : "") + seg[i];
    const std::string ext = lower_extension(rel);
    if (rel.empty() || !(ext == "3mf" || ext == "stl" || ext == "json" || ext == "glb"))
      return send_error(res, 404, "no file '" + rel + "' in fabrication " + id);
    PathCheck pc = resolve_under(studio_dir / "fabrication" / id, req.target, rel);
    if (pc.status != 200) return send_error(res, pc.status, rel + ": " + pc.message);
    auto bytes = read_file_bytes(pc.file);
    if (!bytes) return send_error(res, 404, rel + ": cannot read the file");
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_header("Content-Disposition", "attachment; filename=\"" + pc.file.filename().string() + "\"");
    res.set_content(std::string(bytes->begin(), bytes->end()), content_type(pc.file));
  }

  void get_job(httplib::Response& res, const std::string& id) {
    if (!JobManager::valid_id(id)) return send_error(res, 404, "no job '" + id + "'");
    auto j = jobs->get(id);
    if (!j) return send_error(res, 404, "no job '" + id + "'");
    send_json(res, 200, *j);
  }

  void cancel_job(httplib::Response& res, const std::string& id) {
    if (!JobManager::valid_id(id)) return send_error(res, 404, "no job '" + id + "'");
    switch (jobs->cancel(id)) {
      case JobManager::CancelOutcome::NotFound: return send_error(res, 404, "no job '" + id + "'");
      case JobManager::CancelOutcome::AlreadyFinished: return send_error(res, 409, "job '" + id + "' has already finished");
      case JobManager::CancelOutcome::Requested: return send_json(res, 202, *jobs->get(id));
    }
  }

  // ---- static files ------------------------------------------------------------------------
  void get_static(const httplib::Request& req, httplib::Response& res, const std::string& path) {
    fs::path root = web_dir;
    std::string rel = path == "/" ? "index.html" : path.substr(1);
    static const std::string vendor = "vendor/three/";
    if (rel.compare(0, vendor.size(), vendor) == 0) {
      rel = rel.substr(vendor.size());
      // The library and its add-ons, nothing else of the package (no package.json, no sources).
      if (rel.compare(0, 6, "build/") != 0 && rel.compare(0, 13, "examples/jsm/") != 0)
        return send_error(res, 404, "not found: " + path);
      root = three_dir;
    } else {
      // Our own assets only: node_modules is reachable through /vendor/three alone, and the
      // package files and dot files are not assets.
      const std::string ext = lower_extension(rel);
      if (rel.compare(0, 13, "node_modules/") == 0 || rel.find("/.") != std::string::npos || rel.front() == '.' ||
          !(ext == "html" || ext == "js" || ext == "css" || ext == "png" || ext == "svg" || ext == "ico"))
        return send_error(res, 404, "not found: " + path);
    }
    PathCheck pc = resolve_under(root, req.target, rel);
    if (pc.status != 200) return send_error(res, pc.status, path + ": " + pc.message);
    auto bytes = read_file_bytes(pc.file);
    if (!bytes) return send_error(res, 404, "not found: " + path);
    res.status = 200;
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(bytes->begin(), bytes->end()), content_type(pc.file));
  }

  // ---- routing -----------------------------------------------------------------------------
  // A web page elsewhere can make the browser send requests to the studio: a form POST (an upload
  // into the repository) needs no preflight, and a DNS name rebound to the studio's address can
  // read answers. So on every address the Host must be one of ours, an Origin must be one of ours,
  // and with a token every API request must carry it (request_gate.hpp).
  std::string refuse_foreign(const httplib::Request& req) const {
    if (std::string why = gate->refuse_host(req.has_header("Host"), req.get_header_value("Host")); !why.empty())
      return why;
    if (req.has_header("Origin")) return gate->refuse_origin(req.get_header_value("Origin"));
    return "";
  }

  // The routes whose body is JSON: every state-changing /api/ request but the two file uploads.
  static bool json_route(const std::vector<std::string>& seg, bool get) {
    return !get && !seg.empty() && seg[0] == "api" && !(seg.size() == 2 && (seg[1] == "upload" || seg[1] == "bvh"));
  }

  void handle(const httplib::Request& req, httplib::Response& res) {
    if (std::string why = refuse_foreign(req); !why.empty()) return send_error(res, 403, why);
    if (std::string why = refuse_raw_target(req.target); !why.empty()) return send_error(res, 400, why);
    const std::string& path = req.path;
    if (path.empty() || path.front() != '/') return send_error(res, 400, "path must start with '/'");
    if (path.find('\\') != std::string::npos || path.find('\0') != std::string::npos)
      return send_error(res, 400, "backslash or NUL in the path");
    std::vector<std::string> seg;
    {
      std::string cur;
      std::istringstream s(path.substr(1));
      while (std::getline(s, cur, '/')) seg.push_back(cur);
    }
    for (const auto& s : seg)
      if (s == ".." || s == ".") return send_error(res, 400, "'" + s + "' segment in the path");
    const std::string& m = req.method;
    const bool get = m == "GET" || m == "HEAD";
    auto method_not_allowed = [&](const char* allowed) {
      res.set_header("Allow", allowed);
      send_error(res, 405, m + " is not allowed on " + path + " (use " + allowed + ")");
    };
    if (seg.empty() || seg[0] != "api") {
      if (!get) return method_not_allowed("GET");
      // The page opened as /?token=TOKEN (the address `serve` prints) keeps the token in a cookie,
      // which the page's own requests then carry.
      if (gate->has_token() && gate->token_matches(req.get_param_value("token")))
        res.set_header("Set-Cookie", gate->set_cookie_value());
      return get_static(req, res, path);
    }
    if (!gate->authorized(req.get_header_value("Authorization"), req.get_header_value("Cookie"))) {
      res.set_header("WWW-Authenticate", "Bearer");
      return send_error(res, 401, "this studio needs its token: open the address chimera serve printed "
                                  "(/?token=...) or send Authorization: Bearer TOKEN");
    }
    // One size and one depth limit, one parser, before any JSON route runs; nothing is changed
    // by a refused body.
    json body;
    if (json_route(seg, get)) {
      if (req.body.size() > opt.json_limits.max_bytes)
        return send_error(res, 413, "a JSON request body of " + std::to_string(req.body.size()) +
                                        " bytes exceeds the limit of " + std::to_string(opt.json_limits.max_bytes));
      if (!req.body.empty()) {
        auto parsed = io::parse_json_body(req.body, opt.json_limits);
        if (!parsed) return send_error(res, 400, parsed.error().message);
        body = std::move(*parsed);
      }
    }
    const size_t n = seg.size();
    if (n == 2 && seg[1] == "status") {
      if (!get) return method_not_allowed("GET");
      return send_json(res, 200,
                       {{"name", "chimera studio"},
                        {"version", "0.1.0"},
                        {"repo", repo_dir.filename().string()},
                        {"max_upload_bytes", opt.max_upload_bytes},
                        {"limits", {{"max_json_bytes", opt.json_limits.max_bytes},
                                    {"max_json_depth", opt.json_limits.max_depth},
                                    {"max_triangles", opt.max_triangles},
                                    {"max_queued", opt.jobs.max_queued},
                                    {"job_timeout_s", opt.jobs.timeout_s},
                                    {"keep_hours", opt.jobs.keep_hours}}},
                        {"job_kinds", {"ingest", "evolve", "fabricate", "animate"}},
                        {"views", {"repository", "evolution", "creature", "fabricate"}}});
    }
    if (n == 2 && seg[1] == "repo") {
      if (!get) return method_not_allowed("GET");
      return get_repo(res);
    }
    if (n == 3 && seg[1] == "repo") {
      if (!get) return method_not_allowed("GET");
      return get_entry(req, res, seg[2]);
    }
    if (n == 2 && seg[1] == "upload") {
      if (m != "POST") return method_not_allowed("POST");
      return post_upload(req, res);
    }
    if (n == 2 && seg[1] == "session") {
      if (get) return send_reply(res, session->get());
      if (m == "PUT" || m == "POST") return send_reply(res, session->put(body));
      return method_not_allowed("GET, PUT");
    }
    if (n == 2 && seg[1] == "fabricate") {
      if (m != "POST") return method_not_allowed("POST");
      return post_fabricate(req, body, res);
    }
    if (n >= 4 && seg[1] == "fabrication") {
      if (!get) return method_not_allowed("GET");
      return get_fabrication_file(req, res, seg);
    }
    if (n == 2 && seg[1] == "jobs") {
      if (get) return send_json(res, 200, {{"jobs", jobs->list()}});
      if (m == "POST") return post_job(body, res);
      return method_not_allowed("GET, POST");
    }
    if (n == 3 && seg[1] == "jobs") {
      if (!get) return method_not_allowed("GET");
      return get_job(res, seg[2]);
    }
    if (n == 4 && seg[1] == "jobs" && seg[3] == "cancel") {
      if (m != "POST") return method_not_allowed("POST");
      return cancel_job(res, seg[2]);
    }
    if (n == 2 && seg[1] == "bvh" && m == "POST") return post_bvh(req, res);
    if (animate)
      if (auto r = animate->handle(m, seg, req.target, body)) return send_reply(res, *r);
    if (evolution)
      if (auto r = evolution->handle(m, seg, req.target, body)) return send_reply(res, *r);
    send_error(res, 404, "no API endpoint " + path);
  }
};

}  // namespace

Status run_studio(const StudioOptions& opts) {
  // Before anything is created: elsewhere than on loopback, anyone who reaches the address could
  // read and add entries.
  if (!is_loopback_host(opts.host) && opts.token.empty())
    return bad_input(opts.host, "serving on a non-loopback address needs --token TOKEN (or --token auto to "
                                "generate one): without it anyone who reaches the address could read and add entries");
  Studio st;
  st.opt = opts;
  std::error_code ec;
  st.web_dir = fs::canonical(opts.web, ec);
  if (ec || !fs::is_regular_file(st.web_dir / "index.html"))
    return bad_input(opts.web.string(), "no studio front end here (index.html missing); use --web DIR");
  st.three_dir = st.web_dir / "node_modules" / "three";
  if (!fs::is_regular_file(st.three_dir / "build" / "three.module.js"))
    return bad_input(st.three_dir.string(), "three.js is not installed: run scripts/bootstrap (npm ci in web/)");
  auto r = repo::Repository::open(opts.repo, true);
  if (!r) return r.error();
  st.repository.emplace(std::move(*r));
  st.repo_dir = fs::canonical(opts.repo, ec);
  st.studio_dir = st.repo_dir / "studio";
  st.uploads_dir = st.studio_dir / "uploads";
  // Uploads belong to jobs of this run; what an earlier run left has no job to finish it.
  fs::remove_all(st.uploads_dir, ec);
  fs::create_directories(st.uploads_dir, ec);
  if (ec) return bad_input(st.uploads_dir.string(), "cannot create the studio directory: " + ec.message());
  // The same for the half-written output directories of jobs a killed server left (finished ones
  // have plain 16-hex names; write_fabrication and animate jobs write NAME.tmp-* / .tmp-ID first).
  for (const char* sub : {"fabrication", "animation"}) {
    std::vector<fs::path> stale;
    for (const auto& e : fs::directory_iterator(st.studio_dir / sub, ec))
      if (!JobManager::valid_id(e.path().filename().string())) stale.push_back(e.path());
    for (const auto& p : stale) fs::remove_all(p, ec);
  }

  // Signals go to one thread that stops the server; every other thread (httplib's pool, the job
  // workers) inherits the blocked mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  st.jobs = std::make_unique<JobManager>(st.studio_dir, opts.workers, opts.jobs);
  st.session = std::make_unique<SessionApi>(st.studio_dir, st.repo_mu, *st.repository);
  st.evolution = std::make_unique<EvolutionApi>(st.studio_dir, *st.jobs, st.repo_mu, *st.repository);
  st.animate = std::make_unique<AnimateApi>(st.studio_dir, st.repo_dir, opts.data, *st.jobs, st.repo_mu,
                                            *st.repository, *st.evolution);
  st.jobs->prune_history();

  httplib::Server svr;
  svr.set_payload_max_length(opts.max_upload_bytes);
  // httplib's default adds SO_REUSEPORT, which lets a second studio bind the same port and
  // silently take half of the connections; SO_REUSEADDR alone still allows a quick restart.
  svr.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  auto handler = [&st](const httplib::Request& req, httplib::Response& res) { st.handle(req, res); };
  svr.Get(".*", handler);
  svr.Post(".*", handler);
  svr.Put(".*", handler);
  svr.Delete(".*", handler);
  svr.Patch(".*", handler);
  svr.Options(".*", handler);
  svr.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    Studio::send_error(res, 500, "internal failure: " + what);
  });
  // httplib's own refusals (413 over the size limit, 400 unparsable request) get a JSON body too.
  svr.set_error_handler(httplib::Server::HandlerWithResponse([&opts](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    std::string msg = res.status == 400 ? "malformed request" : "request refused";
    if (res.status == 413) {
      // httplib reads url-encoded forms into memory and caps them far lower than uploads.
      if (req.get_header_value("Content-Type").find("x-www-form-urlencoded") != std::string::npos)
        msg = "a form-urlencoded body is limited to 8 KiB: send a file as multipart/form-data or "
              "application/octet-stream";
      else
        msg = "upload larger than the limit of " + std::to_string(opts.max_upload_bytes) + " bytes";
    }
    Studio::send_error(res, res.status, msg);
    return httplib::Server::HandlerResponse::Handled;
  }));

  int port = opts.port;
  if (port == 0) {
    port = svr.bind_to_any_port(opts.host);
    if (port < 0) return bad_input(opts.host, "cannot bind to any port on this address");
  } else if (!svr.bind_to_port(opts.host, port)) {
    return bad_input(opts.host + ":" + std::to_string(port), "cannot bind (address in use or not local)");
  }
  st.port = port;
  st.gate = std::make_unique<RequestGate>(opts.host, port, opts.allow_hosts, opts.token);
  const bool v6 = opts.host.find(':') != std::string::npos;
  const std::string url = "http://" + (v6 ? "[" + opts.host + "]" : opts.host) + ":" + std::to_string(port) + "/";

  std::atomic<bool> done{false};
  std::thread stopper([&] {
    const timespec tick{0, 200'000'000};
    while (!done) {
      if (sigtimedwait(&sigs, nullptr, &tick) > 0) {
        svr.stop();
        return;
      }
    }
  });
  if (opts.on_listening) opts.on_listening(url, port);
  const bool ok = svr.listen_after_bind();
  done = true;
  stopper.join();
  // Queued jobs end cancelled, running ones are asked to stop at their next check; the repository
  // closes once they have.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(opts.shutdown_grace_ms);
  if (!st.jobs->shutdown(deadline)) {
    // A step that does not reach a check in time (a CGAL repair can run for minutes): exit without
    // it, as a SIGKILL would, but first take the repository lock for up to 0.5 s more, so that
    // no add() is half done, and record the job interrupted with its temporary files removed.
    std::unique_lock<std::mutex> lock(st.repo_mu, std::defer_lock);
    for (int i = 0; i < 10 && !lock.try_lock(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    st.jobs->abandon_running();
    std::fflush(nullptr);
    std::_Exit(ok ? 0 : 1);
  }
  st.jobs.reset();
  if (!ok) return internal_error(url, "the server stopped unexpectedly");
  return {};
}

}  // namespace chimera::studio
