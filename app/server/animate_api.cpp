// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's motion API (animate_api.hpp). The clip is app/animate_run.cpp's, as in
// `chimera animate`.
#include "animate_api.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <future>
#include <random>
#include <set>

#include "../animate_run.hpp"
#include "chimera/core/file.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/repo/repository.hpp"
#include "jobs.hpp"
#include "safe_path.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using api::error;
using api::not_allowed;

const std::set<std::string> kModes = {"walk", "trot", "flap", "survey", "bvh"};


// A shape's name as a file name (entry names already are).
std::string file_stem(const std::string& name) {
  std::string s;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ? c : '_';
  while (!s.empty() && s.front() == '.') s.erase(0, 1);
  return s.substr(0, 64);
}

long long mtime_of(const fs::path& p) {
  std::error_code ec;
  return static_cast<long long>(fs::last_write_time(p, ec).time_since_epoch().count());
}

}  // namespace

fs::path find_data_dir(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv("CHIMERA_DATA_DIR"); env && *env) return env;
#ifdef CHIMERA_DATA_DIR
  return CHIMERA_DATA_DIR;
#else
  return {};
#endif
}

AnimateApi::AnimateApi(fs::path studio_dir, fs::path repo_dir, fs::path data_dir, JobManager& jobs, std::mutex& repo_mu,
                       repo::Repository& repository, EvolutionApi& evolution)
    : studio_dir_(std::move(studio_dir)), out_dir_(studio_dir_ / "animation"), bvh_dir_(studio_dir_ / "bvh"),
      repo_dir_(std::move(repo_dir)), data_dir_(std::move(data_dir)), jobs_(jobs), repo_mu_(repo_mu),
      repository_(repository), evolution_(evolution) {
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  fs::create_directories(bvh_dir_, ec);
  // What jobs and uploads of an earlier run were writing when it stopped: nothing will finish them.
  std::vector<fs::path> stale;
  for (const fs::path& d : {out_dir_, bvh_dir_})
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.path().filename().string().front() == '.') stale.push_back(e.path());
  for (const auto& p : stale) fs::remove_all(p, ec);
}

std::vector<AnimateApi::Motion> AnimateApi::motions() {
  std::vector<Motion> out;
  std::error_code ec;
  if (!data_dir_.empty() && fs::is_directory(data_dir_, ec)) {
    const fs::path root = fs::canonical(data_dir_, ec);
    for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string leaf = it->path().filename().string();
      if (leaf.front() == '.') {
        if (it->is_directory(ec)) it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file(ec) && lower_extension(it->path()) == "bvh")
        out.push_back({fs::relative(it->path(), root, ec).generic_string(), "bundled", root,
                       fs::relative(it->path(), root, ec)});
    }
  }
  std::sort(out.begin(), out.end(), [](const Motion& a, const Motion& b) { return a.name < b.name; });
  std::vector<Motion> up;
  for (const auto& e : fs::directory_iterator(bvh_dir_, ec)) {
    const std::string leaf = e.path().filename().string();
    if (leaf.front() != '.' && e.is_regular_file(ec) && lower_extension(e.path()) == "bvh")
      up.push_back({"uploaded/" + leaf, "uploaded", bvh_dir_, leaf});
  }
  std::sort(up.begin(), up.end(), [](const Motion& a, const Motion& b) { return a.name < b.name; });
  out.insert(out.end(), up.begin(), up.end());
  return out;
}

// Duration and joints come from the loader, once per file version (a BVH is a few
// hundred kilobytes of text).
json AnimateApi::describe(const Motion& m) {
  const fs::path p = m.root / m.rel;
  std::error_code ec;
  const auto key = std::make_pair(fs::file_size(p, ec), mtime_of(p));
  json d;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = cache_.find(p.string());
    if (it != cache_.end() && it->second.first == key) d = it->second.second;
  }
  if (d.is_null()) {
    auto b = io::load_model(p);
    if (b && !b->clips.empty())
      d = {{"duration_s", b->clips.front().duration()}, {"joints", b->skeleton.size()}};
    else
      d = {{"load_error", b ? std::string("no motion") : b.error().message}};
    std::lock_guard<std::mutex> lock(mu_);
    cache_[p.string()] = {key, d};
  }
  json j = {{"name", m.name}, {"source", m.source}, {"file", m.rel.filename().string()}, {"bytes", key.first}};
  j.update(d);
  return j;
}

std::optional<ApiReply> AnimateApi::handle(const std::string& m, const std::vector<std::string>& seg,
                                           const std::string& raw_target, const nlohmann::json& body) {
  const size_t n = seg.size();
  const bool get = m == "GET" || m == "HEAD";
  if (n == 2 && seg[1] == "animate") {
    if (m != "POST") return not_allowed(m, "/api/animate", "POST");
    return post_animate(body, raw_target);
  }
  if (n == 2 && seg[1] == "bvh") {
    if (!get) return not_allowed(m, "/api/bvh", "GET, POST");
    json list = json::array();
    for (const Motion& mo : motions()) list.push_back(describe(mo));
    return ApiReply{200, {{"count", list.size()}, {"motions", list}}, {}, {}};
  }
  if (n >= 2 && seg[1] == "animation") {
    if (!get) return not_allowed(m, "/api/animation/...", "GET");
    if (n != 4) return error(404, "no animation file here (GET /api/animation/ID/NAME.glb)");
    return get_file(seg[2], seg[3], raw_target);
  }
  return std::nullopt;
}

ApiReply AnimateApi::post_animate(const json& body, const std::string& raw_target) {
  json b = body;  // a copy: operator[] below may add the keys it looks up
  if (!b.is_object()) return error(400, "the body must be a JSON object");
  for (const auto& [k, v] : b.items())
    if (k != "name" && k != "evo" && k != "mode" && k != "bvh")
      return error(400, "unknown field \"" + k + "\" (name, evo, mode, bvh)");
  if (b.contains("name") == b.contains("evo"))
    return error(400, "animate needs \"name\" (a repository entry) or \"evo\" (a suggestion id), not both");
  if (!b.contains("mode") || !b["mode"].is_string() || !kModes.count(b["mode"].get<std::string>()))
    return error(400, "\"mode\" must be one of walk, trot, flap, survey, bvh");
  const std::string mode = b["mode"];
  if ((mode == "bvh") != b.contains("bvh"))
    return error(400, mode == "bvh" ? "mode \"bvh\" needs \"bvh\": a motion GET /api/bvh lists"
                                    : "\"bvh\" goes with mode \"bvh\" only");
  app::AnimateArgs args;
  json params = {{"mode", mode}};
  std::string bvh_name;
  if (mode == "bvh") {
    if (!b["bvh"].is_string()) return error(400, "\"bvh\" must be a motion name (GET /api/bvh)");
    bvh_name = b["bvh"];
    std::optional<Motion> found;
    for (Motion& mo : motions())
      if (mo.name == bvh_name) found = mo;
    if (!found) return error(404, "no motion '" + bvh_name + "' (GET /api/bvh lists them)");
    // The name is matched against the listing, never joined to a path; the file may still be a
    // link somewhere else.
    PathCheck pc = resolve_under(found->root, "", found->rel.generic_string());
    if (pc.status != 200) return error(pc.status, bvh_name + ": " + pc.message);
    args.bvh = pc.file.string();
    params["bvh"] = bvh_name;
  } else if (mode == "flap") {
    args.flap = true;
  } else if (mode == "survey") {
    args.survey = true;
  } else {
    args.gait = mode;
  }

  // The creature: an entry, or a suggestion's glb looked up in the current run's state.
  std::string who, stem;
  Result<RiggedModel> model = internal_error("", "no model");
  if (b.contains("name")) {
    if (!b["name"].is_string() || !repo::Repository::valid_name(b["name"]))
      return error(400, "\"name\" must be a repository entry name");
    who = stem = b["name"];
    params["name"] = who;
    std::unique_lock<std::mutex> lock(repo_mu_);
    auto rec = repository_.find(who);
    if (!rec) return error(500, rec.error().what());
    if (!*rec) return error(404, "no entry '" + who + "' in the repository");
    PathCheck pc = resolve_under(repo_dir_, raw_target, who + ".glb");
    if (pc.status != 200) return error(pc.status, who + ".glb: " + pc.message);
    model = repository_.load(who);
  } else {
    const json& e = b["evo"];
    int id = -1;
    if (e.is_number_integer()) id = e.get<int>();
    else if (e.is_string() && !e.get<std::string>().empty() && e.get<std::string>().size() <= 7 &&
             std::all_of(e.get_ref<const std::string&>().begin(), e.get_ref<const std::string&>().end(),
                         [](char c) { return c >= '0' && c <= '9'; }))
      id = std::stoi(e.get<std::string>());
    if (id < 0) return error(400, "\"evo\" must be a suggestion id (a non-negative integer)");
    std::string shape;
    ApiReply r = evolution_.current_shape_glb(id, raw_target, &shape);
    if (r.file.empty()) return r;
    who = "suggestion " + std::to_string(id);
    stem = file_stem(shape.empty() ? "suggestion-" + std::to_string(id) : shape);
    if (stem.empty()) stem = "suggestion-" + std::to_string(id);
    params["evo"] = id;
    model = io::load_model(r.file);
  }
  if (!model) return error(model.error().kind == ErrorKind::BadInput ? 400 : 500, who + ": " + model.error().message);
  if (!model->rigged()) return error(400, who + ": the creature has no skeleton to animate");

  // The motion depends on the skeleton alone (well under a second on every bundled character), so
  // it is made here and a creature it does not fit is refused with the library's message; the job
  // writes the glb, which is as large as the mesh.
  args.in = who;
  auto anim = app::compute_animation(*model, args);
  if (!anim) {
    const Error& e = anim.error();
    const std::string where = !args.bvh.empty() && e.file == args.bvh ? bvh_name : who;
    return error(e.kind == ErrorKind::BadInput ? 400 : 500, where + ": " + e.message);
  }

  auto m = std::make_shared<RiggedModel>(std::move(*model));
  auto a = std::make_shared<app::Animation>(std::move(*anim));
  auto id_promise = std::make_shared<std::promise<std::string>>();
  std::shared_future<std::string> id_future = id_promise->get_future().share();
  const fs::path root = out_dir_;
  const json source = b.contains("name") ? json{{"name", who}} : json{{"evo", params["evo"]}};
  const auto id = jobs_.submit("animate", params, [m, a, root, stem, source, bvh_name, id_future](const JobContext& ctx)
                                                              -> Result<json> {
    const std::string jid = id_future.get();
    ctx.check_cancel();
    ctx.progress(0.1, "add the clip");
    const std::string clip = app::add_clip_first(*m, a->clip);
    ctx.progress(0.2, "write " + stem + ".glb");
    // Written into a dot directory renamed into place, so a file under animation/ID is complete.
    const fs::path tmp = root / (".tmp-" + jid), dir = root / jid;
    std::error_code ec;
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp, ec);
    if (ec) return internal_error(tmp.string(), "cannot create the directory: " + ec.message());
    if (Status s = io::save_model(*m, tmp / (stem + ".glb")); !s) {
      fs::remove_all(tmp, ec);
      return s.error();
    }
    if (ctx.cancel_requested()) {
      fs::remove_all(tmp, ec);
      throw JobCancelled();
    }
    fs::rename(tmp, dir, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      return internal_error(dir.string(), "cannot move the animation into place");
    }
    ctx.progress(1.0, "done");
    json r = app::animation_json(*a, clip, *m);
    r["source"] = source;
    r["name"] = stem;
    if (!bvh_name.empty()) r["bvh"] = bvh_name;
    r["file"] = stem + ".glb";
    r["glb"] = "/api/animation/" + jid + "/" + stem + ".glb";
    r["clip_list"] = json::array();
    for (const Clip& c : m->clips) r["clip_list"].push_back({{"name", c.name}, {"duration", c.duration()}});
    return r;
  }, {}, [](const std::string& jid) { return JobPaths{{"animation/.tmp-" + jid}, {"animation/" + jid}}; });
  if (!id) return error(429, api::kQueueFull);
  id_promise->set_value(*id);
  return ApiReply{202, {{"job", *id}, {"url", "/api/jobs/" + *id}, {"name", stem}}, {}, {}};
}

ApiReply AnimateApi::get_file(const std::string& id, const std::string& leaf, const std::string& raw_target) {
  if (!JobManager::valid_id(id)) return error(404, "no animation '" + id + "'");
  if (leaf.empty() || leaf.front() == '.' || lower_extension(fs::path(leaf)) != "glb")
    return error(404, "no file '" + leaf + "' in animation " + id + " (NAME.glb)");
  PathCheck pc = resolve_under(out_dir_ / id, raw_target, leaf);
  if (pc.status != 200) return error(pc.status, leaf + ": " + pc.message);
  ApiReply r;
  r.file = pc.file;
  return r;
}

ApiReply AnimateApi::upload_bvh(const std::string& filename, const std::string& given, const std::string& content) {
  if (filename.empty() || lower_extension(fs::path(filename)) != "bvh")
    return error(415, given + ": not a BVH file (upload NAME.bvh)");
  if (content.empty()) return error(400, given + ": empty upload");
  std::error_code ec;
  fs::create_directories(bvh_dir_, ec);
  // The loader picks the format by extension, so the file is validated under a .bvh name that
  // the listing skips (a leading dot).
  const fs::path tmp = bvh_dir_ / (".upload-" + api::random_token() + ".bvh");
  if (Status s = write_file_atomic(tmp, content); !s) return error(500, "cannot store the upload: " + s.error().message);
  auto b = io::load_model(tmp);
  if (!b || b->clips.empty() || b->clips.front().channels.empty()) {
    fs::remove(tmp, ec);
    return error(400, filename + ": " + (b ? std::string("the BVH has no motion") : b.error().message));
  }
  std::lock_guard<std::mutex> lock(mu_);
  const std::string base = fs::path(filename).stem().string();
  std::string leaf = filename;
  for (int k = 2;; ++k) {
    const fs::path p = bvh_dir_ / leaf;
    if (!fs::exists(p, ec)) break;
    auto old = read_file_bytes(p);
    if (old && std::string(old->begin(), old->end()) == content) {
      fs::remove(tmp, ec);
      return ApiReply{200, {{"status", "unchanged"}, {"name", "uploaded/" + leaf}}, {}, {}};
    }
    leaf = base.substr(0, 60) + "-" + std::to_string(k) + ".bvh";
  }
  fs::rename(tmp, bvh_dir_ / leaf, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return error(500, "cannot store the upload: " + ec.message());
  }
  const Clip& c = b->clips.front();
  return ApiReply{201,
                  {{"status", "added"},
                   {"name", "uploaded/" + leaf},
                   {"file", leaf},
                   {"bytes", content.size()},
                   {"duration_s", c.duration()},
                   {"joints", b->skeleton.size()}},
                  {},
                  {}};
}

}  // namespace chimera::studio
