// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/repo/repository.hpp"

#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include "chimera/core/hash.hpp"
#include "chimera/core/file.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/repo/dir_lock.hpp"
#include "chimera/repo/folder_state.hpp"
#include "chimera/repo/index_db.hpp"

namespace chimera::repo {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using detail::exec;
using detail::Stmt;
using detail::WriteTransaction;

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

namespace {

constexpr const char* kStaging = ".chimera-staging";

// SHA-256 of one file's bytes (core/hash's sha256_files of it alone); throws when unreadable.
std::string file_hash(const fs::path& p) {
  auto h = sha256_files({p});
  if (!h) throw std::runtime_error(h.error().what());
  return *h;
}

// Removes what an interrupted write of this repository left, and nothing else: the staging
// folder's files, temporary files of core/file's pattern, and pending files whose content is
// exactly what the pending row recorded. Call under the DirLock.
void recover_interrupted_writes(sqlite3* db, const fs::path& dir) {
  std::error_code ec;
  WriteTransaction tx(db);
  bool any = false;
  {
    Stmt p(db, "SELECT file, glb_hash FROM pending");
    while (p.step()) {
      any = true;
      const fs::path f = dir / p.text(0);
      Stmt q(db, "SELECT 1 FROM entries WHERE name = ?");
      q.bind(1, f.stem().string());
      if (!q.step() && fs::is_regular_file(f, ec) && file_hash(f) == p.text(1)) fs::remove(f, ec);
    }
  }
  if (any) exec(db, "DELETE FROM pending");  // no write (and no change of the file) when none
  for (fs::directory_iterator it(dir / kStaging, ec), end; !ec && it != end; it.increment(ec)) fs::remove(it->path(), ec);
  ec.clear();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (is_temporary_sibling(it->path().filename().string()) && it->is_regular_file(ec)) fs::remove(it->path(), ec);
  tx.commit();
}

// The schema version of an index, or an InputError that says the file is corrupt or not ours.
int schema_version(sqlite3* db, const fs::path& dir) {
  sqlite3_stmt* s = nullptr;
  const int rc = sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = 'schema_version'", -1, &s, nullptr);
  int version = -1;
  if (rc == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW) {
    const auto* t = sqlite3_column_text(s, 0);
    version = t ? std::atoi(reinterpret_cast<const char*>(t)) : -1;
  }
  const int code = sqlite3_errcode(db);
  const std::string msg = sqlite3_errmsg(db);
  sqlite3_finalize(s);
  if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT)
    throw InputError("index is corrupt (" + msg + "); rebuild it from the entries with `chimera repo reindex " +
                     dir.string() + "`");
  if (rc != SQLITE_OK) {
    // An index with no tables at all is one whose creation was interrupted (or an empty file):
    // there is nothing in it to lose, so it is made a chimera index.
    sqlite3_stmt* c = nullptr;
    bool empty = false;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master", -1, &c, nullptr) == SQLITE_OK &&
        sqlite3_step(c) == SQLITE_ROW)
      empty = sqlite3_column_int(c, 0) == 0;
    sqlite3_finalize(c);
    if (empty) return 0;
  }
  if (rc != SQLITE_OK || version < 1)
    throw InputError("index.sqlite is not a chimera repository index (" + (rc != SQLITE_OK ? msg : "no schema version") +
                     ")");
  return version;
}

}  // namespace

Result<Repository> Repository::open_index(const fs::path& dir, const fs::path& index, bool create) {
  auto db = std::make_unique<Db>();
  if (sqlite3_open_v2(index.c_str(), &db->handle, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0),
                      nullptr) != SQLITE_OK)
    return bad_input(index.string(), std::string("cannot open index: ") +
                                         (db->handle ? sqlite3_errmsg(db->handle) : "out of memory"));
  return guard(index.string(), [&]() -> Repository {
    sqlite3_busy_timeout(db->handle, 30000);
    const int v = create ? 0 : schema_version(db->handle, dir);  // 0: a new index
    if (v > detail::kSchemaVersion)
      throw InputError("index has schema version " + std::to_string(v) + ", newer than this chimera supports");
    exec(db->handle, "PRAGMA foreign_keys = ON");
    exec(db->handle, "PRAGMA synchronous = FULL");
    if (v != detail::kSchemaVersion) {  // a new index, or an older one to migrate (additive tables)
      WriteTransaction tx(db->handle);
      exec(db->handle, detail::kSchema);
      Stmt ins(db->handle, "INSERT OR REPLACE INTO meta(key, value) VALUES('schema_version', ?)");
      ins.bind(1, std::to_string(detail::kSchemaVersion)).step();
      tx.commit();
    }
    return Repository(dir, std::move(db));
  });
}

Result<Repository> Repository::open(const fs::path& dir, bool create) {
  const FolderState st = inspect_folder(dir);
  if (std::string why = folder_refusal(dir, st, create); !why.empty()) return bad_input(dir.string(), why);
  std::error_code ec;
  if (st.kind != FolderKind::Repository) {
    fs::create_directories(dir, ec);
    if (ec) return bad_input(dir.string(), "cannot create repository directory: " + ec.message());
  }
  auto lock = DirLock::acquire(dir);
  if (!lock) return lock.error();
  auto r = open_index(dir, dir / "index.sqlite", st.kind != FolderKind::Repository);
  if (!r) return r;
  if (Status s = guard(dir.string(), [&] { recover_interrupted_writes(r->db_->handle, dir); }); !s) return s.error();
  return r;
}

Result<Repository> Repository::init(const fs::path& dir, bool adopt) {
  const FolderState st = inspect_folder(dir);
  if (st.kind == FolderKind::NotDirectory) return bad_input(dir.string(), "exists and is not a directory");
  if (!adopt && (st.kind == FolderKind::Foreign || st.kind == FolderKind::EntriesNoIndex))
    return bad_input(dir.string(), "is not empty (" + std::to_string(st.other_files + st.entry_files.size()) +
                                       " item(s)); add --adopt to make a repository of the models in it");
  if (st.kind == FolderKind::Repository) return open(dir, false);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return bad_input(dir.string(), "cannot create repository directory: " + ec.message());
  auto lock = DirLock::acquire(dir);
  if (!lock) return lock.error();
  return open_index(dir, dir / "index.sqlite", true);
}

void Repository::insert_rows(const EntryRecord& rec, const std::string& glb_hash) {
  sqlite3* db = db_->handle;
  Stmt e(db,
         "INSERT INTO entries(name, class, source_file, source_hash, glb_hash, vertices, triangles, joints, clips, "
         "unit_scale, ingest_seconds, timings, report) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?)");
  e.bind(1, rec.name).bind(2, rec.character_class).bind(3, rec.source_file).bind(4, rec.source_hash);
  e.bind(5, glb_hash).bind(6, rec.vertices).bind(7, rec.triangles);
  e.bind(8, rec.joints).bind(9, rec.clips).bind(10, rec.unit_scale);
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
}

Status Repository::add(const RiggedModel& model, const EntryRecord& record) {
  if (!valid_name(record.name))
    return bad_input(record.name, "invalid entry name (use letters, digits, '_', '-', '.'; at most 64)");
  const fs::path glb = glb_path(record.name);
  auto lock = DirLock::acquire(dir_);
  if (!lock) return lock.error();
  return guard(glb.string(), [&]() -> Status {
    sqlite3* db = db_->handle;
    std::error_code ec;
    {
      Stmt q(db, "SELECT 1 FROM entries WHERE name = ?");
      q.bind(1, record.name);
      if (q.step())
        throw InputError("an entry named '" + record.name + "' exists already (choose another --name)");
    }
    if (fs::exists(glb, ec))
      throw InputError("a file of that name that is not an entry of this repository is in the folder (choose another --name)");
    EntryRecord rec = record;
    rec.vertices = model.mesh.num_vertices();
    rec.triangles = model.mesh.num_faces();
    rec.joints = model.skeleton.size();
    rec.clips = static_cast<int>(model.clips.size());
    const EntryProvenance prov{rec.name, rec.source_hash, rec.ingest_seconds, rec.timings_json, rec.report_json};
    const bool has_prov = model.meta.entry && model.meta.entry->name == prov.name &&
                          model.meta.entry->source_hash == prov.source_hash;
    RiggedModel copy;
    if (!has_prov) {
      copy = model;
      copy.meta.entry = prov;
    }
    const fs::path staged = dir_ / kStaging / glb.filename();
    fs::create_directories(staged.parent_path(), ec);
    io::SaveOptions so;
    so.entry_record = true;
    if (Status s = io::save_model(has_prov ? model : copy, staged, so); !s) return s;
    const std::string glb_hash = file_hash(staged);
    {
      WriteTransaction tx(db);
      Stmt p(db, "INSERT OR REPLACE INTO pending(file, glb_hash) VALUES(?, ?)");
      p.bind(1, glb.filename().string()).bind(2, glb_hash).step();
      tx.commit();
    }
    try {
      WriteTransaction tx(db);
      fs::rename(staged, glb);
      insert_rows(rec, glb_hash);
      Stmt d(db, "DELETE FROM pending WHERE file = ?");
      d.bind(1, glb.filename().string()).step();
      tx.commit();
    } catch (...) {
      recover_interrupted_writes(db, dir_);
      throw;
    }
    return Status();
  });
}

Status Repository::remove(const std::string& name) {
  auto lock = DirLock::acquire(dir_);
  if (!lock) return lock.error();
  return guard(dir_.string(), [&]() -> Status {
    sqlite3* db = db_->handle;
    const std::string file = glb_path(name).filename().string();
    {
      WriteTransaction tx(db);
      Stmt h(db, "SELECT glb_hash FROM entries WHERE name = ?");
      h.bind(1, name);
      if (!h.step()) throw InputError("no entry named '" + name + "'");
      // The file is recorded as pending removal in the same transaction, so a kill before the
      // unlink leaves a pending row that the next open() completes.
      Stmt p(db, "INSERT OR REPLACE INTO pending(file, glb_hash) VALUES(?, ?)");
      p.bind(1, file).bind(2, h.text(0)).step();
      Stmt d(db, "DELETE FROM entries WHERE name = ?");
      d.bind(1, name).step();
      tx.commit();
    }
    recover_interrupted_writes(db, dir_);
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
  auto m = io::load_model(glb_path(name), lo);
  if (m) m->meta.entry.reset();
  return m;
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
