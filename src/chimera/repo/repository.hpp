// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The shape repository: a directory with one canonical processed glb per character (DIR/NAME.glb)
// and an SQLite index (DIR/index.sqlite) of what was ingested.
//
// Crash safety: an entry's glb is renamed into place inside the index transaction that inserts
// its rows, before COMMIT. So a row always has its file; a kill can at most leave a glb without a
// row or a temporary file, which open() removes. The index is the truth.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera::repo {

struct PartRecord {
  std::string label;
  std::vector<std::string> joint_chain;  // joint names, root of the part first
  std::vector<int> loop_sizes;           // vertices per boundary loop
  double area = 0.0;
  double volume = 0.0;  // volume enclosed by the part closed at its loops (0 when unknown)
};

struct EntryRecord {
  std::string name;
  std::string character_class;  // "humanoid", "quadruped", "bird"
  std::string source_file;
  std::string source_hash;      // SHA-256 over the source file and its attached animation files
  std::string glb_hash;         // SHA-256 of DIR/NAME.glb, checked by verify
  int vertices = 0;
  int triangles = 0;
  int joints = 0;
  int clips = 0;
  double unit_scale = 1.0;
  double ingest_seconds = 0.0;
  std::string timings_json = "{}";  // per-step seconds
  std::string report_json = "{}";   // what each step did
  std::optional<SymmetryPlane> symmetry;
  std::vector<PartRecord> parts;
};

struct VerifyProblem {
  std::string name;
  std::string problem;
};

struct VerifyReport {
  int entries = 0;
  std::vector<VerifyProblem> problems;
  bool ok() const { return problems.empty(); }
};

class Repository {
 public:
  // Opens DIR (creating it and the index when `create`), and removes what an interrupted write left.
  static Result<Repository> open(const std::filesystem::path& dir, bool create);
  Repository(Repository&&) noexcept;
  Repository& operator=(Repository&&) noexcept;
  ~Repository();

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path glb_path(const std::string& name) const;

  // Adds the model as NAME.glb with its record, atomically. Fails if the name is taken.
  Status add(const RiggedModel& model, const EntryRecord& record);
  Status remove(const std::string& name);
  Result<std::vector<EntryRecord>> list() const;
  Result<std::optional<EntryRecord>> find(const std::string& name) const;
  Result<std::optional<EntryRecord>> find_by_source_hash(const std::string& hash) const;
  Result<RiggedModel> load(const std::string& name) const;
  // Checks each entry against its file: present, hash, readable, counts, and the ingest invariants
  // (closed 2-manifold, normalized weights).
  Result<VerifyReport> verify() const;

  // A name that is a safe file stem: [A-Za-z0-9_.-], not starting with '.', at most 64 chars.
  static bool valid_name(const std::string& name);

 private:
  struct Db;
  Repository(std::filesystem::path dir, std::unique_ptr<Db> db);
  std::filesystem::path dir_;
  std::unique_ptr<Db> db_;
};

}  // namespace chimera::repo
