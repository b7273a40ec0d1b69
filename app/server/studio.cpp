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

#include "../ingest_record.hpp"
#include "chimera/core/file.hpp"
#include "chimera/core/hash.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"
#include "chimera/repo/repository.hpp"
#include "animate_api.hpp"
#include "fabricate_job.hpp"
#include "evolve_api.hpp"
#include "jobs.hpp"
#include "safe_path.hpp"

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

// Single-file formats an upload may have: a glTF with external buffers or an IQM with separate
// animation files would need several files, which one upload cannot carry.
const std::set<std::string> kUploadFormats = {"glb", "gltf", "iqm", "off", "obj", "fbx", "dae", "ply", "stl", "x"};

// Rough share of an ingest's time spent before each step starts (measured on the bundled
// characters: the rig and weights steps dominate unrigged inputs).
double ingest_fraction(const std::string& step) {
  static const std::map<std::string, double> at = {{"load", 0.02},    {"watertight", 0.05}, {"label", 0.2},
                                                   {"rig", 0.2},      {"frame", 0.3},       {"weights", 0.45},
                                                   {"segment", 0.7},  {"symmetry", 0.85},   {"check", 0.92},
                                                   {"store", 0.97}};
  auto it = at.find(step);
  return it == at.end() ? 0.0 : it->second;
}

const char* content_type(const fs::path& p) {
  const std::string e = lower_extension(p);
  if (e == "html") return "text/html; charset=utf-8";
  if (e == "js" || e == "mjs") return "text/javascript; charset=utf-8";
  if (e == "css") return "text/css; charset=utf-8";
  if (e == "png") return "image/png";
  if (e == "svg") return "image/svg+xml";
  if (e == "ico") return "image/x-icon";
  if (e == "glb") return "model/gltf-binary";
  if (e == "json") return "application/json";
  if (e == "3mf") return "model/3mf";
  if (e == "stl") return "model/stl";
  return "application/octet-stream";
}

using api::random_token;

// The last component of a client-given file name (browsers send a bare name, curl may send a
// path with either separator), made safe as a file name.
std::string sanitize_filename(const std::string& given) {
  std::string s = given.substr(given.find_last_of("/\\") == std::string::npos ? 0 : given.find_last_of("/\\") + 1);
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  while (!s.empty() && s.front() == '.') s.erase(0, 1);
  if (s.size() > 100) s = s.substr(s.size() - 100);
  return s;
}

json symmetry_json(const std::optional<SymmetryPlane>& s) {
  if (!s) return nullptr;
  return {{"normal", {s->normal.x(), s->normal.y(), s->normal.z()}}, {"offset", s->offset}, {"error", s->error}};
}

struct Studio {
  StudioOptions opt;
  fs::path repo_dir, web_dir, three_dir, studio_dir, uploads_dir;
  int port = 0;
  bool loopback = true;

  // One Repository shared by all requests: opening one per request would run open()'s cleanup
  // of temporary files while another request's add() is writing one.
  std::mutex repo_mu;
  std::optional<repo::Repository> repository;

  std::mutex session_mu;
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

  // ---- session ---------------------------------------------------------------------------
  fs::path session_file() const { return studio_dir / "session.json"; }

  json read_session() {
    json s = {{"selected", json::array()}};
    std::ifstream in(session_file());
    if (in) {
      json j = json::parse(in, nullptr, false);
      if (j.is_object() && j.contains("selected") && j["selected"].is_array()) s = j;
    }
    return s;
  }

  void get_session(httplib::Response& res) {
    std::lock_guard<std::mutex> lock(session_mu);
    send_json(res, 200, read_session());
  }

  void put_session(const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!parse_body(req, res, body)) return;
    if (!body.contains("selected") || !body["selected"].is_array())
      return send_error(res, 400, "session needs \"selected\": an array of entry names");
    std::vector<std::string> selected;
    {
      std::lock_guard<std::mutex> lock(repo_mu);
      for (const json& n : body["selected"]) {
        if (!n.is_string() || !repo::Repository::valid_name(n.get<std::string>()))
          return send_error(res, 400, "\"selected\" holds something that is not an entry name");
        auto rec = repository->find(n.get<std::string>());
        if (!rec) return send_error(res, rec.error());
        if (!*rec) return send_error(res, 404, "no entry '" + n.get<std::string>() + "' in the repository");
        if (std::find(selected.begin(), selected.end(), n.get<std::string>()) == selected.end())
          selected.push_back(n.get<std::string>());
      }
    }
    std::lock_guard<std::mutex> lock(session_mu);
    json s = read_session();
    s["selected"] = selected;
    s["updated"] = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    if (Status st = write_file_atomic(session_file(), s.dump(1) + "\n"); !st) return send_error(res, st.error());
    send_json(res, 200, s);
  }

  // ---- jobs ------------------------------------------------------------------------------
  static bool parse_body(const httplib::Request& req, httplib::Response& res, json& out) {
    try {
      out = json::parse(req.body);
    } catch (const json::parse_error& e) {
      send_error(res, 400, std::string("bad JSON: ") + e.what());
      return false;
    }
    if (!out.is_object()) {
      send_error(res, 400, "bad JSON: expected an object");
      return false;
    }
    return true;
  }

  // Queues the ingest of a stored upload. The job removes the upload when it ends.
  std::string submit_ingest(const std::string& token, const std::string& filename, const std::string& name,
                            std::optional<CharacterClass> cls) {
    const fs::path dir = uploads_dir / ("job-" + token);
    const fs::path file = dir / filename;
    json params = {{"upload", token}, {"file", filename}};
    if (!name.empty()) params["name"] = name;
    if (cls) params["class"] = to_string(*cls);
    JobFn fn = [this, file, filename, name, cls](const JobContext& ctx) -> Result<json> {
      return ingest_upload(ctx, file, filename, name, cls);
    };
    return jobs->submit("ingest", params, fn, [dir] {
      std::error_code ec;
      fs::remove_all(dir, ec);
    });
  }

  // The body of `chimera ingest` for one file: the same loader, ingest_character, index record
  // and repository add.
  Result<json> ingest_upload(const JobContext& ctx, const fs::path& file, const std::string& filename,
                             const std::string& name, std::optional<CharacterClass> cls) {
    ctx.progress(ingest_fraction("load"), "load");
    auto hash = sha256_files(io::input_files(file));
    if (!hash) return hash.error();
    auto model = io::load_model(file);
    if (!model) return bad_input(filename, model.error().message);
    const std::string base = name.empty() ? app::entry_name_from(filename) : name;
    model->meta.name = base;
    model->meta.source_file = filename;
    IngestOptions opts;
    opts.character_class = cls;
    opts.progress = [&](const std::string& step) {
      ctx.check_cancel();
      ctx.progress(ingest_fraction(step), step);
    };
    ctx.check_cancel();
    auto r = ingest_character(*model, opts);
    ctx.check_cancel();
    if (!r) {
      Error e = r.error();
      e.file = filename;  // the user's name for the file, not the upload directory's
      return e;
    }
    ctx.progress(ingest_fraction("store"), "store");
    std::lock_guard<std::mutex> lock(repo_mu);
    // Checked again under the lock: two tabs may upload the same file at once.
    auto known = repository->find_by_source_hash(*hash);
    if (!known) return known.error();
    if (*known) return json{{"status", "unchanged"}, {"name", (*known)->name}, {"file", filename}};
    std::string final_name = base;
    for (int k = 2;; ++k) {
      auto taken = repository->find(final_name);
      if (!taken) return taken.error();
      if (!*taken) break;
      if (!name.empty()) return bad_input(filename, "entry name '" + name + "' is taken");
      final_name = base.substr(0, 60) + "-" + std::to_string(k);
    }
    r->model.meta.name = final_name;
    r->model.meta.entry = app::provenance(final_name, *hash, *r);
    if (Status s = repository->add(r->model, app::make_record(final_name, filename, *hash, *r)); !s) return s.error();
    const RiggedModel& m = r->model;
    return json{{"status", "added"},
                {"name", final_name},
                {"file", filename},
                {"class", to_string(m.meta.character_class)},
                {"vertices", m.mesh.num_vertices()},
                {"triangles", m.mesh.num_faces()},
                {"joints", m.skeleton.size()},
                {"parts", m.meta.parts.size()},
                {"report", r->report.to_json()}};
  }

  static Result<std::optional<CharacterClass>> class_param(const std::string& s) {
    if (s.empty() || s == "auto") return std::optional<CharacterClass>{};
    auto c = parse_character_class(s);
    if (!c || *c == CharacterClass::Unknown)
      return bad_input("", "unknown character class '" + s + "' (use auto, humanoid, quadruped or bird)");
    return std::optional<CharacterClass>{*c};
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
    const std::string id = submit_ingest(token, filename, name, *cls);
    out["job"] = id;
    out["url"] = "/api/jobs/" + id;
    send_json(res, 202, out);
  }

  void post_job(const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!parse_body(req, res, body)) return;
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
    json params = {{"upload", token}, {"file", filename}};
    if (!name.empty()) params["name"] = name;
    if (*cls) params["class"] = to_string(**cls);
    const fs::path file = dir / filename;
    std::optional<CharacterClass> c = *cls;
    const std::string id = jobs->submit(
        "ingest", params,
        [this, file, filename, name, c](const JobContext& ctx) { return ingest_upload(ctx, file, filename, name, c); },
        [dir] {
          std::error_code e2;
          fs::remove_all(dir, e2);
        });
    send_json(res, 202, {{"job", id}, {"url", "/api/jobs/" + id}});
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
  void post_fabricate(const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!parse_body(req, res, body)) return;
    if (!body.contains("name") || !body["name"].is_string() || !repo::Repository::valid_name(body["name"]))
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
    const std::string id = jobs->submit("fabricate", r->params, [m, r, glb, root, id_future](const JobContext& ctx) {
      const std::string jid = id_future.get();
      return run_fabricate_job(ctx, *m, *r, glb, root / jid, "/api/fabrication/" + jid + "/");
    });
    id_promise->set_value(id);
    send_json(res, 202, {{"job", id}, {"url", "/api/jobs/" + id}});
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
  // A web page elsewhere can make the browser send requests to a loopback port: a form POST
  // (an upload into the repository) needs no preflight, and a DNS name rebound to 127.0.0.1 can
  // read answers. So on loopback the Host must be ours, and a state-changing request that says
  // where it comes from must come from our own origin.
  std::string refuse_foreign(const httplib::Request& req) const {
    const std::string p = ":" + std::to_string(port);
    if (loopback && req.has_header("Host")) {
      const std::string h = req.get_header_value("Host");
      if (h != "127.0.0.1" + p && h != "localhost" + p && h != "[::1]" + p && h != opt.host + p)
        return "unexpected Host header '" + h + "' (the studio answers only on its own address)";
    }
    if (req.method != "GET" && req.method != "HEAD" && req.has_header("Origin")) {
      const std::string o = req.get_header_value("Origin");
      if (!req.has_header("Host") || o != "http://" + req.get_header_value("Host"))
        return "cross-origin request from '" + o + "' refused";
    }
    return "";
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
      return get_static(req, res, path);
    }
    const size_t n = seg.size();
    if (n == 2 && seg[1] == "status") {
      if (!get) return method_not_allowed("GET");
      return send_json(res, 200,
                       {{"name", "chimera studio"},
                        {"version", "0.1.0"},
                        {"repo", repo_dir.filename().string()},
                        {"max_upload_bytes", opt.max_upload_bytes},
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
      if (get) return get_session(res);
      if (m == "PUT" || m == "POST") return put_session(req, res);
      return method_not_allowed("GET, PUT");
    }
    if (n == 2 && seg[1] == "fabricate") {
      if (m != "POST") return method_not_allowed("POST");
      return post_fabricate(req, res);
    }
    if (n >= 4 && seg[1] == "fabrication") {
      if (!get) return method_not_allowed("GET");
      return get_fabrication_file(req, res, seg);
    }
    if (n == 2 && seg[1] == "jobs") {
      if (get) return send_json(res, 200, {{"jobs", jobs->list()}});
      if (m == "POST") return post_job(req, res);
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
      if (auto r = animate->handle(m, seg, req.target, req.body)) return send_reply(res, *r);
    if (evolution)
      if (auto r = evolution->handle(m, seg, req.target, req.body)) return send_reply(res, *r);
    send_error(res, 404, "no API endpoint " + path);
  }
};

}  // namespace

Status run_studio(const StudioOptions& opts) {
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

  // Signals go to one thread that stops the server; every other thread (httplib's pool, the job
  // workers) inherits the blocked mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  st.jobs = std::make_unique<JobManager>(st.studio_dir / "jobs", opts.workers);
  st.evolution = std::make_unique<EvolutionApi>(st.studio_dir, *st.jobs, st.repo_mu, *st.repository);
  st.animate = std::make_unique<AnimateApi>(st.studio_dir, st.repo_dir, opts.data, *st.jobs, st.repo_mu,
                                            *st.repository, *st.evolution);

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
  st.loopback = opts.host == "127.0.0.1" || opts.host == "localhost" || opts.host == "::1";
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
  st.jobs.reset();  // cancels and joins running jobs before the repository closes
  if (!ok) return internal_error(url, "the server stopped unexpectedly");
  return {};
}

}  // namespace chimera::studio
