// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/repo/repository.hpp"

#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include "chimera/core/hash.hpp"
#include "chimera/core/file.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"

namespace chimera::repo {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kSchemaVersion = 1;

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS entries(
  name TEXT PRIMARY KEY,
  class TEXT NOT NULL,
  source_file TEXT NOT NULL,
  source_hash TEXT NOT NULL UNIQUE,
  glb_hash TEXT NOT NULL,
  vertices INTEGER NOT NULL,
  triangles INTEGER NOT NULL,
  joints INTEGER NOT NULL,
  clips INTEGER NOT NULL,
  unit_scale REAL NOT NULL,
  ingest_seconds REAL NOT NULL,
  timings TEXT NOT NULL,
  report TEXT NOT NULL,
  created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));
CREATE TABLE IF NOT EXISTS parts(
  entry TEXT NOT NULL REFERENCES entries(name) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  label TEXT NOT NULL,
  joint_chain TEXT NOT NULL,
  loop_sizes TEXT NOT NULL,
  area REAL NOT NULL,
  volume REAL NOT NULL,
  PRIMARY KEY(entry, idx));
CREATE TABLE IF NOT EXISTS symmetry(
  entry TEXT PRIMARY KEY REFERENCES entries(name) ON DELETE CASCADE,
  nx REAL NOT NULL, ny REAL NOT NULL, nz REAL NOT NULL, offset REAL NOT NULL, error REAL NOT NULL);
)sql";

// A prepared statement that finalizes itself.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("index query failed: ") + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, int v) {
    sqlite3_bind_int(s_, i, v);
    return *this;
  }
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("index update failed: ") + sqlite3_errmsg(db_));
  }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(s_, c);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  double real(int c) const { return sqlite3_column_double(s_, c); }
  int integer(int c) const { return sqlite3_column_int(s_, c); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string m = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error("index: " + m);
  }
}

// BEGIN IMMEDIATE takes the write lock, so writers (and recovery) never interleave across
// processes. Rolls back unless committed.
class WriteTransaction {
 public:
  explicit WriteTransaction(sqlite3* db) : db_(db) { exec(db, "BEGIN IMMEDIATE"); }
  ~WriteTransaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

const char* kSelectEntry =
    "SELECT name, class, source_file, source_hash, glb_hash, vertices, triangles, joints, clips, unit_scale, "
    "ingest_seconds, timings, report FROM entries";

EntryRecord read_entry(sqlite3* db, const Stmt& s) {
  EntryRecord r;
  r.name = s.text(0);
  r.character_class = s.text(1);
  r.source_file = s.text(2);
  r.source_hash = s.text(3);
  r.glb_hash = s.text(4);
  r.vertices = s.integer(5);
  r.triangles = s.integer(6);
  r.joints = s.integer(7);
  r.clips = s.integer(8);
  r.unit_scale = s.real(9);
  r.ingest_seconds = s.real(10);
  r.timings_json = s.text(11);
  r.report_json = s.text(12);
  Stmt p(db, "SELECT label, joint_chain, loop_sizes, area, volume FROM parts WHERE entry = ? ORDER BY idx");
  p.bind(1, r.name);
  while (p.step()) {
    PartRecord part;
    part.label = p.text(0);
    part.joint_chain = json::parse(p.text(1)).get<std::vector<std::string>>();
    part.loop_sizes = json::parse(p.text(2)).get<std::vector<int>>();
    part.area = p.real(3);
    part.volume = p.real(4);
    r.parts.push_back(std::move(part));
  }
  Stmt y(db, "SELECT nx, ny, nz, offset, error FROM symmetry WHERE entry = ?");
  y.bind(1, r.name);
  if (y.step()) {
    SymmetryPlane plane;
    plane.normal = Eigen::Vector3d(y.real(0), y.real(1), y.real(2));
    plane.offset = y.real(3);
    plane.error = y.real(4);
    r.symmetry = plane;
  }
  return r;
}

}  // namespace

struct Repository::Db {
  sqlite3* handle = nullptr;
  ~Db() {
    if (handle) sqlite3_close(handle);
  }
};

Repository::Repository(fs::path dir, std::unique_ptr<Db> db) : dir_(std::move(dir)), db_(std::move(db)) {}
Repository::Repository(Repository&&) noexcept = default;
Repository& Repository::operator=(Repository&&) noexcept = default;
Repository::~Repository() = default;

bool Repository::valid_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] == '.') return false;
  for (unsigned char c : name)
    if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

fs::path Repository::glb_path(const std::string& name) const { return dir_ / (name + ".glb"); }

Result<Repository> Repository::open(const fs::path& dir, bool create) {
  const fs::path index = dir / "index.sqlite";
  std::error_code ec;
  if (!fs::exists(index, ec)) {
    if (!create) return bad_input(dir.string(), "not a chimera repository (no index.sqlite)");
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) return bad_input(dir.string(), "exists and is not a directory");
    fs::create_directories(dir, ec);
    if (ec) return bad_input(dir.string(), "cannot create repository directory: " + ec.message());
  }
  auto db = std::make_unique<Db>();
  if (sqlite3_open_v2(index.c_str(), &db->handle, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0),
                      nullptr) != SQLITE_OK)
    return bad_input(index.string(), std::string("cannot open index: ") +
                                         (db->handle ? sqlite3_errmsg(db->handle) : "out of memory"));
  return guard(index.string(), [&]() -> Repository {
    sqlite3_busy_timeout(db->handle, 30000);
    exec(db->handle, "PRAGMA foreign_keys = ON");
    exec(db->handle, "PRAGMA synchronous = FULL");
    {
      WriteTransaction tx(db->handle);
      exec(db->handle, kSchema);
      Stmt v(db->handle, "SELECT value FROM meta WHERE key = 'schema_version'");
      if (v.step()) {
        if (std::stoi(v.text(0)) > kSchemaVersion)
          throw InputError("index has schema version " + v.text(0) + ", newer than this chimera supports");
      } else {
        Stmt ins(db->handle, "INSERT INTO meta(key, value) VALUES('schema_version', ?)");
        ins.bind(1, std::to_string(kSchemaVersion)).step();
      }
      // Under the write lock no other process is between rename and commit, so every glb without a
      // row and every temporary file is debris of an interrupted write.
      for (const auto& e : fs::directory_iterator(dir)) {
        const std::string f = e.path().filename().string();
        if (f.size() > 1 && f[0] == '.' && f.find(".tmp-") != std::string::npos) {
          fs::remove(e.path(), ec);
        } else if (e.path().extension() == ".glb") {
          Stmt q(db->handle, "SELECT 1 FROM entries WHERE name = ?");
          q.bind(1, e.path().stem().string());
          if (!q.step()) fs::remove(e.path(), ec);
        }
      }
      tx.commit();
    }
    return Repository(dir, std::move(db));
  });
}

Status Repository::add(const RiggedModel& model, const EntryRecord& rec) {
  if (!valid_name(rec.name))
    return bad_input(rec.name, "invalid entry name (use letters, digits, '_', '-', '.'; at most 64)");
  const fs::path glb = glb_path(rec.name);
  return guard(glb.string(), [&]() -> Status {
    sqlite3* db = db_->handle;
    WriteTransaction tx(db);
    {
      Stmt q(db, "SELECT 1 FROM entries WHERE name = ?");
      q.bind(1, rec.name);
      if (q.step()) throw InputError("an entry named '" + rec.name + "' exists already (choose another --name)");
    }
    if (Status s = io::save_model(model, glb); !s) return s;
    auto bytes = read_file_bytes(glb);
    if (!bytes) return bytes.error();
    const std::string glb_hash = sha256_hex(std::string(bytes->begin(), bytes->end()));

    Stmt e(db,
           "INSERT INTO entries(name, class, source_file, source_hash, glb_hash, vertices, triangles, joints, clips, "
           "unit_scale, ingest_seconds, timings, report) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?)");
    e.bind(1, rec.name).bind(2, rec.character_class).bind(3, rec.source_file).bind(4, rec.source_hash);
    e.bind(5, glb_hash).bind(6, model.mesh.num_vertices()).bind(7, model.mesh.num_faces());
    e.bind(8, model.skeleton.size()).bind(9, static_cast<int>(model.clips.size())).bind(10, rec.unit_scale);
    e.bind(11, rec.ingest_seconds).bind(12, rec.timings_json).bind(13, rec.report_json);
    e.step();
    for (size_t i = 0; i < rec.parts.size(); ++i) {
      const auto& p = rec.parts[i];
      Stmt ps(db, "INSERT INTO parts(entry, idx, label, joint_chain, loop_sizes, area, volume) VALUES(?,?,?,?,?,?,?)");
      ps.bind(1, rec.name).bind(2, static_cast<int>(i)).bind(3, p.label).bind(4, json(p.joint_chain).dump());
      ps.bind(5, json(p.loop_sizes).dump()).bind(6, p.area).bind(7, p.volume);
      ps.step();
    }
    if (rec.symmetry) {
      const auto& y = *rec.symmetry;
      Stmt ys(db, "INSERT INTO symmetry(entry, nx, ny, nz, offset, error) VALUES(?,?,?,?,?,?)");
      ys.bind(1, rec.name).bind(2, y.normal.x()).bind(3, y.normal.y()).bind(4, y.normal.z());
      ys.bind(5, y.offset).bind(6, y.error);
      ys.step();
    }
    try {
      tx.commit();
    } catch (...) {
      std::error_code ec;
      fs::remove(glb, ec);
      throw;
    }
    return Status();
  });
}

Status Repository::remove(const std::string& name) {
  return guard(dir_.string(), [&]() -> Status {
    sqlite3* db = db_->handle;
    WriteTransaction tx(db);
    Stmt d(db, "DELETE FROM entries WHERE name = ?");
    d.bind(1, name).step();
    if (sqlite3_changes(db) == 0) throw InputError("no entry named '" + name + "'");
    tx.commit();
    // A kill here leaves an orphan glb, which the next open() removes.
    std::error_code ec;
    fs::remove(glb_path(name), ec);
    return Status();
  });
}

Result<std::vector<EntryRecord>> Repository::list() const {
  return guard(dir_.string(), [&] {
    std::vector<EntryRecord> out;
    Stmt s(db_->handle, (std::string(kSelectEntry) + " ORDER BY name").c_str());
    while (s.step()) out.push_back(read_entry(db_->handle, s));
    return out;
  });
}

Result<std::optional<EntryRecord>> Repository::find(const std::string& name) const {
  return guard(dir_.string(), [&]() -> std::optional<EntryRecord> {
    Stmt s(db_->handle, (std::string(kSelectEntry) + " WHERE name = ?").c_str());
    s.bind(1, name);
    if (!s.step()) return std::nullopt;
    return read_entry(db_->handle, s);
  });
}

Result<std::optional<EntryRecord>> Repository::find_by_source_hash(const std::string& hash) const {
  return guard(dir_.string(), [&]() -> std::optional<EntryRecord> {
    Stmt s(db_->handle, (std::string(kSelectEntry) + " WHERE source_hash = ?").c_str());
    s.bind(1, hash);
    if (!s.step()) return std::nullopt;
    return read_entry(db_->handle, s);
  });
}

Result<RiggedModel> Repository::load(const std::string& name) const {
  auto rec = find(name);
  if (!rec) return rec.error();
  if (!rec.value()) return bad_input(dir_.string(), "no entry named '" + name + "'");
  io::LoadOptions lo;
  lo.sibling_animations = false;
  return io::load_model(glb_path(name), lo);
}

Result<VerifyReport> Repository::verify() const {
  auto entries = list();
  if (!entries) return entries.error();
  VerifyReport rep;
  for (const auto& e : entries.value()) {
    ++rep.entries;
    auto problem = [&](std::string what) { rep.problems.push_back({e.name, std::move(what)}); };
    const fs::path glb = glb_path(e.name);
    auto bytes = read_file_bytes(glb);
    if (!bytes) {
      problem("file " + glb.filename().string() + " is missing");
      continue;
    }
    if (sha256_hex(std::string(bytes->begin(), bytes->end())) != e.glb_hash) {
      problem("file " + glb.filename().string() + " does not match its recorded hash");
      continue;
    }
    io::LoadOptions lo;
    lo.sibling_animations = false;
    auto m = io::load_model(glb, lo);
    if (!m) {
      problem(m.error().message);
      continue;
    }
    if (m->mesh.num_vertices() != e.vertices || m->mesh.num_faces() != e.triangles || m->skeleton.size() != e.joints ||
        static_cast<int>(m->clips.size()) != e.clips)
      problem("counts in the file differ from the index");
    const auto topo = analyze_topology(m->mesh.F, m->mesh.num_vertices());
    if (!topo.closed() || !topo.manifold() || !topo.oriented() || topo.components != 1)
      problem("surface is not one closed oriented 2-manifold");
    if (m->rigged())
      if (auto err = validate_weights(m->weights, 1e-4); !err.empty()) problem(err);
  }
  return rep;
}

}  // namespace chimera::repo
