// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Internal to repo/: the SQLite index's schema and the few statement helpers the repository uses.
// Errors are thrown (std::runtime_error, InputError) and turned into Status by guard() at the
// public boundary.
#include <sqlite3.h>

#include <stdexcept>
#include <string>

#include "chimera/repo/repository.hpp"

namespace chimera::repo::detail {

// Version 2 added `pending` (files being written, so that recovery removes only what it wrote).
constexpr int kSchemaVersion = 2;

inline const char* kSchema = R"sql(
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
CREATE TABLE IF NOT EXISTS pending(
  file TEXT PRIMARY KEY,
  glb_hash TEXT NOT NULL,
  started TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));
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

inline void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string m = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error("index: " + m);
  }
}

// BEGIN IMMEDIATE takes the write lock, so writers never interleave across processes. Rolls back
// unless committed.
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

}  // namespace chimera::repo::detail

namespace chimera::repo {

// The repository's connection to its index.
struct Repository::Db {
  sqlite3* handle = nullptr;
  ~Db() {
    if (handle) sqlite3_close(handle);
  }
};

}  // namespace chimera::repo
