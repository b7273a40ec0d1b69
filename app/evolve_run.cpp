// SPDX-License-Identifier: GPL-3.0-or-later
// The evolve run directory (evolve_run.hpp), shared by `chimera evolve` and the studio.
#include "evolve_run.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "chimera/animate/automatic_clip.hpp"
#include "chimera/animate/clip_surface_check.hpp"
#include "chimera/core/file.hpp"
#include "chimera/evolve/evolve_set.hpp"
#include "chimera/evolve/render_thumbnail.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/repo/repository.hpp"

namespace chimera::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool is_cancelled(const EvolveHooks& h) { return h.cancelled && h.cancelled(); }
Error cancelled_error(const fs::path& where) { return internal_error(where.string(), "cancelled"); }

// Surface checks (animate/clip_surface_check.hpp) of the clips one generation wrote.
struct SurfaceSummary {
  int clips = 0;          // clips checked (the suggestions' own, carried and automatic)
  int dropped = 0;        // clips over the limit, not written (automatic, carried or source clips)
  int over_limit = 0;     // written clips over the limit (none: they are dropped)
  double max_stretch = 1.0;
  std::string worst;      // "NAME.glb: CLIP at T s (JOINT)"
  double dropped_max = 0; // the worst clip dropped, the same way
  std::string dropped_worst;
  void note_dropped(const std::string& file, const SurfaceCheck& c) {
    if (c.max_stretch <= dropped_max) return;
    dropped_max = c.max_stretch;
    char buf[96];
    std::snprintf(buf, sizeof buf, " at %.2f s (%.1fx)", c.stretch_time, c.max_stretch);
    dropped_worst = file + ": " + c.clip + buf + " (" + c.stretch_joint + ")";
  }
  void add(const std::string& file, const SurfaceCheck& c, const SurfaceCheckOptions& o) {
    ++clips;
    if (!c.passed(o)) ++over_limit;
    if (c.max_stretch > max_stretch) {
      max_stretch = c.max_stretch;
      char buf[64];
      std::snprintf(buf, sizeof buf, " at %.2f s", c.stretch_time);
      worst = file + ": " + c.clip + buf + " (" + c.stretch_joint + ")";
    }
  }
  nlohmann::json to_json(const SurfaceCheckOptions& o) const {
    return {{"clips", clips},     {"max_stretch", max_stretch}, {"worst", worst},           {"over_limit", over_limit},
            {"dropped", dropped}, {"dropped_worst", dropped_worst}, {"limit", o.max_stretch}};
  }
};

// The one place suggestions become files (the animate stage will add clips here).
// A suggestion with parts from other sources, or without a clip of its own (its main body came
// from an unrigged mesh), gets the automatic clip first (animate/automatic_clip.hpp: its sources'
// clips carried over, else a walk, flap or sway), so that every suggestion opens animated with
// all its parts moving; one that cannot move keeps what it has. Every clip is surface checked
// (animate/clip_surface_check.hpp); one that stretches the surface past the limit is not written.
Status write_suggestion_glb(const RiggedModel& m, const fs::path& file, SurfaceSummary& surface) {
  const SurfaceCheckOptions so;
  RiggedModel animated = m;
  if (m.clips.empty() || !m.source_clips.empty())
    if (auto c = automatic_clip(m)) animated.clips.insert(animated.clips.begin(), std::move(c->clip));
  // A clip that tears this body is not written, the automatic one or one carried from the sources
  // (main's, the parts' source clips): a part's own fall or swim replayed on a new body can pull it
  // apart.
  const std::string name = file.filename().string();
  std::vector<Clip> clips;
  for (Clip& c : animated.clips) {
    const SurfaceCheck check = clip_surface_check(animated, c, so);
    if (!check.passed(so)) { ++surface.dropped, surface.note_dropped(name, check); continue; }
    surface.add(name, check, so);
    clips.push_back(std::move(c));
  }
  std::vector<SourceClip> sources;
  for (SourceClip& c : animated.source_clips) {
    SurfaceCheck check = clip_surface_check(animated, c.clip, so);
    check.clip = c.source + ":" + c.clip.name;
    if (!check.passed(so)) { ++surface.dropped, surface.note_dropped(name, check); continue; }
    surface.add(name, check, so);
    sources.push_back(std::move(c));
  }
  if (clips.empty() && !m.clips.empty()) {
    // Every clip it had tore it: it still opens moving, with a procedural walk, flap or sway.
    RiggedModel bare = animated;
    bare.clips.clear();
    bare.source_clips.clear();
    if (auto c = automatic_clip(bare)) {
      const SurfaceCheck check = clip_surface_check(bare, c->clip, so);
      if (check.passed(so)) surface.add(name, check, so), clips.push_back(std::move(c->clip));
      else ++surface.dropped, surface.note_dropped(name, check);
    }
  }
  animated.clips = std::move(clips);
  animated.source_clips = std::move(sources);
  return io::save_model(animated, file);
}

// "CesiumMan", "cesium_man" and "cesium-man" all name the same entry.
std::string name_key(const std::string& s) {
  std::string k;
  for (char c : s)
    if (std::isalnum(static_cast<unsigned char>(c))) k += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return k;
}

fs::path three_source() {
  if (const char* d = std::getenv("CHIMERA_THREE_DIR"); d && *d) return d;
#ifdef CHIMERA_THREE_DIR
  return CHIMERA_THREE_DIR;
#else
  return {};
#endif
}

// The three.js modules the gallery imports, with their relative layout.
const std::vector<std::string> kThreeFiles = {
    "build/three.module.js",          "build/three.core.js",
    "examples/jsm/loaders/GLTFLoader.js", "examples/jsm/utils/BufferGeometryUtils.js",
    "examples/jsm/utils/SkeletonUtils.js", "examples/jsm/controls/OrbitControls.js"};

bool copy_three(const fs::path& out_dir) {
  const fs::path src = three_source();
  for (const auto& f : kThreeFiles)
    if (src.empty() || !fs::exists(src / f)) return false;
  for (const auto& f : kThreeFiles) {
    fs::create_directories((out_dir / "three" / f).parent_path());
    fs::copy_file(src / f, out_dir / "three" / f, fs::copy_options::overwrite_existing);
  }
  return true;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

json record_json_impl(const EvolveRecord& r) {
  return {{"id", r.id},     {"generation", r.generation}, {"name", r.name},           {"file", r.file},
          {"parents", r.parents}, {"tool", r.tool},     {"parts", r.parts},         {"detail", r.detail},
          {"preference", r.preference}, {"fitness", r.fitness}, {"plausibility", r.plausibility}};
}

json lineage_json(const EvolveRunState& st) {
  json shapes = json::array();
  for (const EvolveRecord& r : st.records) shapes.push_back(record_json_impl(r));
  json gens = json::array();
  for (const EvolveGenStats& g : st.generations)
    gens.push_back({{"generation", g.generation},
                    {"diversity", g.diversity},
                    {"candidates", g.candidates},
                    {"failed", g.failed},
                    {"implausible", g.implausible},
                    {"suggestions", g.suggestions},
                    {"selected_before", g.selected_before}});
  return {{"shapes", shapes}, {"generations", gens}};
}

json state_json(const EvolveRunState& st) {
  json j = lineage_json(st);
  j["seed"] = st.seed;
  j["count"] = st.count;
  j["generation"] = st.generation;
  j["next_id"] = st.next_id;
  j["stopped"] = st.stopped;
  j["population"] = st.population;
  return j;
}

Result<EvolveRunState> parse_state(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return bad_input(file.string(), "no evolve state here (not an evolve --out directory?)");
  return guard(file.string(), [&]() -> EvolveRunState {
    json j;
    try {
      j = json::parse(in);
    } catch (const std::exception& e) {
      throw InputError(std::string("unreadable state: ") + e.what());
    }
    EvolveRunState st;
    try {
      st.seed = j.at("seed").get<unsigned long long>();
      st.count = j.at("count").get<int>();
      st.generation = j.at("generation").get<int>();
      st.next_id = j.at("next_id").get<int>();
      st.stopped = j.at("stopped").get<bool>();
      st.population = j.at("population").get<std::vector<int>>();
      for (const auto& r : j.at("shapes")) {
        EvolveRecord x;
        x.id = r.at("id");
        x.generation = r.at("generation");
        x.name = r.at("name");
        x.file = r.at("file");
        x.parents = r.at("parents").get<std::vector<int>>();
        x.tool = r.at("tool");
        x.parts = r.at("parts").get<std::vector<std::string>>();
        x.detail = r.at("detail");
        x.preference = r.at("preference");
        x.fitness = r.at("fitness");
        x.plausibility = r.at("plausibility");
        st.records.push_back(std::move(x));
      }
      for (const auto& g : j.at("generations")) {
        EvolveGenStats s;
        s.generation = g.at("generation");
        s.diversity = g.at("diversity");
        s.candidates = g.at("candidates");
        s.failed = g.at("failed");
        s.implausible = g.at("implausible");
        s.suggestions = g.at("suggestions");
        s.selected_before = g.at("selected_before").get<std::vector<int>>();
        st.generations.push_back(s);
      }
    } catch (const json::exception& e) {
      throw InputError(std::string("malformed state: ") + e.what());
    }
    return st;
  });
}

EvolveRecord to_record(const Individual& x, const std::string& file) {
  return {x.id, x.generation, x.parents, x.tool, x.detail, x.name, file, x.parts, x.preference, x.fitness,
          x.plausible.score};
}

std::string gallery_html(int generation, const std::vector<Individual>& s, double diversity, bool three) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>chimera evolve: generation "
    << generation << "</title>\n<style>\nbody{font-family:sans-serif;margin:1em;background:#fafafa}\n"
    << ".grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(200px,1fr));gap:12px}\n"
    << "figure{margin:0;background:#fff;border:1px solid #ddd;padding:6px;cursor:pointer}\n"
    << "figure img{width:100%;display:block}\nfigcaption{font-size:12px}\n"
    << "#view{width:100%;height:480px;border:1px solid #ccc;background:#eee;margin-bottom:1em}\n</style>\n";
  if (three)
    h << "<script type=\"importmap\">{\"imports\":{\"three\":\"../three/build/three.module.js\","
         "\"three/addons/\":\"../three/examples/jsm/\"}}</script>\n";
  h << "</head><body>\n<h1>Generation " << generation << "</h1>\n<p>" << s.size()
    << " suggestions, diversity " << diversity
    << ". Pick the ids you like and run <code>chimera evolve --continue DIR --select ID,ID</code>. "
    << "The 3D view needs the run directory served over HTTP (for example <code>python3 -m http.server</code> "
    << "in it), as browsers do not load modules from files.</p>\n<div id=\"view\"></div>\n<div class=\"grid\">\n";
  for (const Individual& x : s) {
    std::string parents;
    for (int p : x.parents) parents += (parents.empty() ? "" : ", ") + std::to_string(p);
    h << "<figure data-glb=\"" << x.name << ".glb\"><img src=\"" << x.name << ".png\" alt=\"" << x.name
      << "\"><figcaption><b>#" << x.id << "</b> " << html_escape(x.tool) << ": " << html_escape(x.detail)
      << "<br>parents " << parents << "</figcaption></figure>\n";
  }
  h << "</div>\n";
  if (three)
    h << "<script type=\"module\">\n"
         "import * as THREE from 'three';\n"
         "import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';\n"
         "import { OrbitControls } from 'three/addons/controls/OrbitControls.js';\n"
         "const el = document.getElementById('view');\n"
         "const renderer = new THREE.WebGLRenderer({antialias: true});\n"
         "renderer.setSize(el.clientWidth, el.clientHeight); el.appendChild(renderer.domElement);\n"
         "const scene = new THREE.Scene(); scene.background = new THREE.Color(0xeeeeee);\n"
         "scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 2.5));\n"
         "const sun = new THREE.DirectionalLight(0xffffff, 1.5); sun.position.set(1, 2, 3); scene.add(sun);\n"
         "const camera = new THREE.PerspectiveCamera(40, el.clientWidth / el.clientHeight, 0.01, 100);\n"
         "const controls = new OrbitControls(camera, renderer.domElement);\n"
         "let current = null, mixer = null; const clock = new THREE.Clock();\n"
         "function show(url) {\n"
         "  new GLTFLoader().load(url, (g) => {\n"
         "    if (current) scene.remove(current);\n"
         "    current = g.scene; scene.add(current);\n"
         "    const box = new THREE.Box3().setFromObject(current), c = box.getCenter(new THREE.Vector3());\n"
         "    const r = box.getSize(new THREE.Vector3()).length();\n"
         "    camera.position.set(c.x + 0.6 * r, c.y + 0.3 * r, c.z + 1.2 * r); controls.target.copy(c);\n"
         "    mixer = null;\n"
         "    if (g.animations.length) { mixer = new THREE.AnimationMixer(current); "
         "mixer.clipAction(g.animations[0]).play(); }\n"
         "  });\n"
         "}\n"
         "document.querySelectorAll('figure').forEach((f) => f.addEventListener('click', () => show(f.dataset.glb)));\n"
         "const first = document.querySelector('figure'); if (first) show(first.dataset.glb);\n"
         "renderer.setAnimationLoop(() => { if (mixer) mixer.update(clock.getDelta()); controls.update(); "
         "renderer.render(scene, camera); });\n"
         "</script>\n";
  h << "</body></html>\n";
  return h.str();
}

Status write_text(const fs::path& file, const std::string& text) {
  std::ofstream o(file, std::ios::binary);
  o << text;
  o.close();
  if (!o) return internal_error(file.string(), "cannot write");
  return {};
}

struct GenerationFiles {
  double render_seconds = 0, write_seconds = 0;
  SurfaceSummary surface;
};

// Writes gen_N/ into dir (which the caller renames into place).
Result<GenerationFiles> write_generation(const fs::path& dir, int generation, const std::vector<Individual>& s,
                                         double diversity, bool three, const EvolveHooks& hooks) {
  GenerationFiles t;
  fs::create_directories(dir);
  for (const Individual& x : s) {
    if (is_cancelled(hooks)) return cancelled_error(dir);
    auto t0 = std::chrono::steady_clock::now();
    if (Status st = write_suggestion_glb(x.model, dir / (x.name + ".glb"), t.surface); !st) return st.error();
    auto t1 = std::chrono::steady_clock::now();
    auto png = render_thumbnail(x.model);
    if (!png) return png.error();
    std::ofstream o(dir / (x.name + ".png"), std::ios::binary);
    o.write(reinterpret_cast<const char*>(png->data()), static_cast<std::streamsize>(png->size()));
    if (!o) return internal_error((dir / (x.name + ".png")).string(), "cannot write");
    auto t2 = std::chrono::steady_clock::now();
    t.write_seconds += std::chrono::duration<double>(t1 - t0).count();
    t.render_seconds += std::chrono::duration<double>(t2 - t1).count();
  }
  if (Status st = write_text(dir / "gallery.html", gallery_html(generation, s, diversity, three)); !st)
    return st.error();
  return t;
}

fs::path temp_sibling(const fs::path& p) {
  std::random_device rd;
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".tmp-%08x", rd());
  return p.parent_path() / (p.filename().string() + suffix);
}


// Evolves `gens` generations from st.population, writing each into run_dir (or a temporary
// directory renamed into run_dir/gen_N when `atomic_gens`), updating st.
Status evolve_into(const fs::path& run_dir, EvolveRunState& st, std::map<int, Individual>& shapes, int gens,
                   const EvolveHooks& hooks, bool three, bool atomic_gens, const std::vector<int>& selected,
                   EvolveRunResult& sum) {
  EvolveOptions opts;
  opts.count = st.count;
  opts.seed = st.seed;
  opts.threads = hooks.threads;
  if (hooks.cancelled) opts.cancelled = hooks.cancelled;
  for (int g = 0; g < gens && !st.stopped; ++g) {
    if (is_cancelled(hooks)) return cancelled_error(run_dir);
    const int gen = st.generation + 1;
    std::vector<const Individual*> pop;
    for (int id : st.population) pop.push_back(&shapes.at(id));
    if (hooks.progress) opts.progress = [&](int done, int total) { hooks.progress(gen, done, total); };
    auto r = evolve_generation(pop, gen, st.next_id, opts);
    if (is_cancelled(hooks)) return cancelled_error(run_dir);
    if (!r) return r.error();
    if (hooks.writing) hooks.writing(gen, r->suggestions.size());
    const std::string gname = "gen_" + std::to_string(gen);
    const fs::path target = run_dir / gname;
    const fs::path dir = atomic_gens ? temp_sibling(target) : target;
    auto files = write_generation(dir, gen, r->suggestions, r->diversity, three, hooks);
    if (!files) {
      std::error_code ec;
      if (atomic_gens) fs::remove_all(dir, ec);
      return files.error();
    }
    if (atomic_gens) {
      std::error_code ec;
      fs::remove_all(target, ec);
      fs::rename(dir, target, ec);
      if (ec) return internal_error(target.string(), "cannot move the generation into place: " + ec.message());
    }
    EvolveGenStats gs{gen, r->diversity, r->candidates, r->failed, r->implausible, static_cast<int>(r->suggestions.size()),
                      g == 0 ? selected : std::vector<int>{}};
    st.generations.push_back(gs);
    std::map<std::string, int> tools;
    std::vector<int> next_pop;
    for (Individual& x : r->suggestions) {
      ++tools[x.tool];
      st.records.push_back(to_record(x, gname + "/" + x.name + ".glb"));
      next_pop.push_back(x.id);
      shapes.emplace(x.id, std::move(x));
    }
    // The next set: this generation's suggestions, with the inputs and the user's picks kept as
    // parents and donors (their preference steers which offspring are made and kept).
    for (const EvolveRecord& rec : st.records)
      if ((rec.generation == 0 || rec.preference >= 1.0) &&
          std::find(next_pop.begin(), next_pop.end(), rec.id) == next_pop.end())
        next_pop.push_back(rec.id);
    std::sort(next_pop.begin(), next_pop.end());
    st.population = next_pop;
    st.next_id += static_cast<int>(r->suggestions.size());
    st.generation = gen;
    const bool stop = r->diversity < opts.min_diversity;
    if (stop) st.stopped = true;
    sum.merge_seconds += r->merge_seconds;
    sum.render_seconds += files->render_seconds;
    sum.write_seconds += files->write_seconds;
    json tj = json::object();
    for (const auto& [k, v] : tools) tj[k] = v;
    sum.generations.push_back({{"generation", gen},
                               {"suggestions", r->suggestions.size()},
                               {"diversity", r->diversity},
                               {"candidates", r->candidates},
                               {"failed", r->failed},
                               {"implausible", r->implausible},
                               {"tools", tj},
                               {"merge_seconds", r->merge_seconds},
                               {"render_seconds", files->render_seconds},
                               {"surface_check", files->surface.to_json(SurfaceCheckOptions{})},
                               {"stopped", stop}});
    if (hooks.generation_done) hooks.generation_done(sum.generations.back());
  }
  return {};
}

Result<Individual> load_shape(const fs::path& run_dir, const EvolveRecord& r, const EvolveOptions& opts) {
  auto m = io::load_model(run_dir / r.file);
  if (!m) return m.error();
  Individual x;
  x.id = r.id;
  x.generation = r.generation;
  x.parents = r.parents;
  x.tool = r.tool;
  x.parts = r.parts;
  x.detail = r.detail;
  x.name = r.name;
  x.model = std::move(*m);
  x.model.meta.name = r.name;
  x.preference = r.preference;
  score_individual(x, opts);
  return x;
}

}  // namespace

json evolve_record_json(const EvolveRecord& r) { return record_json_impl(r); }
json evolve_lineage_json(const EvolveRunState& st) { return lineage_json(st); }
Result<EvolveRunState> read_evolve_state(const fs::path& dir) { return parse_state(dir / "state.json"); }

Result<std::vector<std::string>> resolve_entry_names(const std::vector<repo::EntryRecord>& entries,
                                                     const std::vector<std::string>& names,
                                                     const std::string& repo_label) {
  std::vector<std::string> resolved;
  for (const auto& n : names) {
    const repo::EntryRecord* hit = nullptr;
    for (const auto& e : entries)
      if (name_key(e.name) == name_key(n)) hit = &e;
    if (!hit) {
      std::string avail;
      for (const auto& e : entries) avail += (avail.empty() ? "" : ", ") + e.name;
      return bad_input(repo_label, "no entry named '" + n + "' (entries: " + avail + ")");
    }
    if (std::find(resolved.begin(), resolved.end(), hit->name) != resolved.end())
      return bad_input("", "--from names '" + hit->name + "' twice");
    resolved.push_back(hit->name);
  }
  return resolved;
}

std::string check_selection(const EvolveRunState& st, const std::vector<int>& ids) {
  for (int id : ids) {
    const bool known =
        std::any_of(st.records.begin(), st.records.end(), [&](const EvolveRecord& r) { return r.id == id; });
    if (id < 0 || !known)
      return "no shape " + std::to_string(id) + " in this run (ids 0 to " + std::to_string(st.next_id - 1) + ")";
  }
  return "";
}

Result<EvolveRunResult> evolve_new_run(std::vector<EvolveInput> inputs, const fs::path& out, int count,
                                       unsigned long long seed, int generations, const EvolveHooks& hooks) {
  EvolveRunResult res;
  res.dir = out;
  EvolveRunState& st = res.state;
  st.seed = seed;
  st.count = count;
  std::map<int, Individual> shapes;
  EvolveOptions opts;
  const fs::path tmp = temp_sibling(out);
  std::error_code ec;
  fs::create_directories(tmp / "inputs", ec);
  if (ec) return internal_error(tmp.string(), "cannot create: " + ec.message());
  auto fail = [&](const Error& e) -> Result<EvolveRunResult> {
    std::error_code ec2;
    fs::remove_all(tmp, ec2);
    return e;
  };
  for (EvolveInput& in : inputs) {
    const std::string file = "inputs/" + in.name + ".glb";
    fs::copy_file(in.glb, tmp / file, ec);
    if (ec) return fail(internal_error((tmp / file).string(), "cannot copy: " + ec.message()));
    Individual x;
    x.id = st.next_id++;
    x.name = in.name;
    x.model = std::move(in.model);
    x.model.meta.name = in.name;
    score_individual(x, opts);
    st.records.push_back(to_record(x, file));
    st.population.push_back(x.id);
    shapes.emplace(x.id, std::move(x));
  }
  const bool three = copy_three(tmp);
  if (!three && hooks.warning) hooks.warning("three.js not found (set CHIMERA_THREE_DIR); gallery without 3D view");
  if (Status s = evolve_into(tmp, st, shapes, generations, hooks, three, false, {}, res); !s) return fail(s.error());
  if (Status s = write_text(tmp / "lineage.json", lineage_json(st).dump(2) + "\n"); !s) return fail(s.error());
  if (Status s = write_text(tmp / "state.json", state_json(st).dump(2) + "\n"); !s) return fail(s.error());
  if (is_cancelled(hooks)) return fail(cancelled_error(out));
  if (fs::exists(out)) fs::remove(out, ec);  // an empty directory
  fs::rename(tmp, out, ec);
  if (ec) return fail(internal_error(out.string(), "cannot move the run into place: " + ec.message()));
  return res;
}

Result<EvolveRunResult> evolve_continue_run(const fs::path& dir, EvolveRunState st, const std::vector<int>& selected,
                                            int generations, const EvolveHooks& hooks) {
  if (st.stopped && selected.empty())
    return bad_input(dir.string(), "this run stopped (diversity below the threshold); --select shapes to go on");
  if (std::string why = check_selection(st, selected); !why.empty()) return bad_input(dir.string(), why);
  st.stopped = false;
  for (EvolveRecord& r : st.records)
    if (std::find(selected.begin(), selected.end(), r.id) != selected.end()) r.preference = 1.0;
  for (int id : selected)
    if (std::find(st.population.begin(), st.population.end(), id) == st.population.end()) st.population.push_back(id);
  std::sort(st.population.begin(), st.population.end());

  EvolveOptions opts;
  std::map<int, Individual> shapes;
  for (const EvolveRecord& r : st.records)
    if (std::find(st.population.begin(), st.population.end(), r.id) != st.population.end()) {
      if (is_cancelled(hooks)) return cancelled_error(dir);
      auto x = load_shape(dir, r, opts);
      if (!x) return x.error();
      shapes.emplace(r.id, std::move(*x));
    }
  const bool three = fs::exists(dir / "three" / kThreeFiles[0]) || copy_three(dir);
  EvolveRunResult res;
  res.dir = dir;
  if (Status s = evolve_into(dir, st, shapes, generations, hooks, three, true, selected, res); !s) return s.error();
  if (is_cancelled(hooks)) return cancelled_error(dir);
  if (Status s = write_file_atomic(dir / "lineage.json", lineage_json(st).dump(2) + "\n"); !s) return s.error();
  if (Status s = write_file_atomic(dir / "state.json", state_json(st).dump(2) + "\n"); !s) return s.error();
  res.state = std::move(st);
  return res;
}

}  // namespace chimera::app
