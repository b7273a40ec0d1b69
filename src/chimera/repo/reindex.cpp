// SPDX-License-Identifier: GPL-3.0-or-later
// Repository::reindex and Repository::index_entry_file: the index rebuilt from the entry records
// that Repository::add stores in each entry's own glb (scene extras chimera.entry).
#include <sqlite3.h>

#include <algorithm>
#include <ctime>

#include "chimera/core/file.hpp"
#include "chimera/core/hash.hpp"
#include "chimera/io/load.hpp"
#include "chimera/repo/dir_lock.hpp"
#include "chimera/repo/entry_record.hpp"
#include "chimera/repo/folder_state.hpp"
#include "chimera/repo/index_db.hpp"
#include "chimera/repo/repository.hpp"

namespace chimera::repo {

namespace fs = std::filesystem;

namespace {

// "20261221T153000Z"
std::string utc_stamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

// How an existing index.sqlite stands: a chimera index, not a database (or damaged), or another
// program's database.
enum class IndexState { Ours, Corrupt, Foreign };

IndexState index_state(const fs::path& index) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(index.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return IndexState::Corrupt;
  }
  sqlite3_stmt* s = nullptr;
  const int rc = sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = 'schema_version'", -1, &s, nullptr);
  const bool row = rc == SQLITE_OK && sqlite3_step(s) == SQLITE_ROW;
  const int code = sqlite3_errcode(db);
  sqlite3_finalize(s);
  IndexState st = IndexState::Foreign;
  if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT) st = IndexState::Corrupt;
  else if (!row) {
    // No tables at all: an index whose creation was interrupted, not another program's database.
    sqlite3_stmt* c = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master", -1, &c, nullptr) == SQLITE_OK &&
        sqlite3_step(c) == SQLITE_ROW && sqlite3_column_int(c, 0) == 0)
      st = IndexState::Corrupt;
    sqlite3_finalize(c);
  } else {
    sqlite3_stmt* q = nullptr;
    if (sqlite3_prepare_v2(db, "PRAGMA quick_check", -1, &q, nullptr) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW) {
      const auto* t = sqlite3_column_text(q, 0);
      st = (t && std::string(reinterpret_cast<const char*>(t)) == "ok") ? IndexState::Ours : IndexState::Corrupt;
    } else {
      st = IndexState::Corrupt;
    }
    sqlite3_finalize(q);
  }
  sqlite3_close(db);
  return st;
}

}  // namespace

Status Repository::index_entry_file(const std::string& file_name) {
  const fs::path file = dir_ / file_name;
  return guard(file.string(), [&]() -> Status {
    if (!is_entry_file(file)) throw InputError("not an entry file of chimera (no entry record named after the file)");
    io::LoadOptions lo;
    lo.sibling_animations = false;
    auto m = io::load_model(file, lo);
    if (!m) return m.error();
    EntryRecord rec = entry_record(*m, *m->meta.entry);
    if (rec.source_hash.empty()) rec.source_hash = "unknown:" + rec.name;  // never equal to a real hash
    auto glb_hash = sha256_files({file});
    if (!glb_hash) return glb_hash.error();
    detail::WriteTransaction tx(db_->handle);
    insert_rows(rec, *glb_hash);
    tx.commit();
    return Status();
  });
}

Result<ReindexReport> Repository::reindex(const fs::path& dir) {
  const FolderState st = inspect_folder(dir);
  if (st.kind == FolderKind::Absent) return bad_input(dir.string(), "no such folder");
  if (st.kind == FolderKind::NotDirectory) return bad_input(dir.string(), "exists and is not a directory");
  auto lock = DirLock::acquire(dir);
  if (!lock) return lock.error();
  ReindexReport rep;
  const fs::path index = dir / "index.sqlite";
  std::error_code ec;
  if (fs::exists(index, ec)) {
    const IndexState is = index_state(index);
    if (is == IndexState::Foreign)
      return bad_input(index.string(), "is not a chimera repository index; move it away, then reindex");
    // A whole-file check (quick_check), so damage past the first page is found too.
    if (is == IndexState::Corrupt) {
      rep.moved_aside = (dir / ("index.sqlite.corrupt-" + utc_stamp())).string();
      for (const char* suffix : {"-journal", "-wal", "-shm"})
        if (fs::exists(index.string() + suffix, ec)) fs::rename(index.string() + suffix, rep.moved_aside + suffix, ec);
      fs::rename(index, rep.moved_aside, ec);
      if (ec) return internal_error(index.string(), "cannot move the corrupt index aside: " + ec.message());
    }
  }
  // The new index is made in the staging folder and renamed into place, so a kill leaves the old.
  const fs::path staged = dir / ".chimera-staging" / "index.sqlite";
  fs::create_directories(staged.parent_path(), ec);
  fs::remove(staged, ec);
  fs::remove(staged.string() + "-journal", ec);
  {
    auto r = open_index(dir, staged, true);
    if (!r) return r.error();
    std::vector<fs::path> glbs;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".glb" && it->is_regular_file(ec)) glbs.push_back(it->path());
    std::sort(glbs.begin(), glbs.end());
    for (const fs::path& g : glbs) {
      if (!is_entry_file(g)) {
        rep.skipped.push_back(g.filename().string());
        continue;
      }
      if (Status s = r->index_entry_file(g.filename().string()); !s)
        rep.problems.push_back({g.stem().string(), s.error().message});
      else
        rep.indexed.push_back(g.stem().string());
    }
  }
  // A journal left beside the old index would be replayed into the new one: keep it aside.
  for (const char* suffix : {"-journal", "-wal", "-shm"})
    if (fs::exists(index.string() + suffix, ec))
      fs::rename(index.string() + suffix, index.string() + suffix + ".old-" + utc_stamp(), ec);
  fs::rename(staged, index, ec);
  if (ec) return internal_error(index.string(), "cannot move the rebuilt index into place: " + ec.message());
  return rep;
}

}  // namespace chimera::repo
