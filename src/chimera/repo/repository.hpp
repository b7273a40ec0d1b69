// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The shape repository: a directory with one canonical processed glb per character (DIR/NAME.glb)
// and an SQLite index (DIR/index.sqlite) of what was ingested.
//
// What the repository writes in DIR, and all it ever removes: index.sqlite (and SQLite's journal),
// .chimera-lock, .chimera-staging/ (files being written), NAME.glb of its entries, and temporary
// files named by core/file's is_temporary_sibling pattern. Every other file in DIR is left as it is.
//
// Crash safety: an entry's glb is first written in .chimera-staging/, its name and hash recorded in
// the index's `pending` table, then renamed into place inside the transaction that inserts its rows
// and deletes the pending row. A kill can leave a staged file, a temporary file or a pending row
// whose file has exactly the recorded hash: recovery (open(), under the repository lock) removes
// those and nothing else. A folder that is not a repository is never opened as one: see
// folder_state.hpp.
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

struct ReindexReport {
  std::vector<std::string> indexed;    // entry names, from NAME.glb files with their entry record
  std::vector<std::string> skipped;    // .glb files that are not entries (left alone)
  std::vector<VerifyProblem> problems;  // entry files that could not be indexed (left alone)
  std::string moved_aside;             // where a corrupt index.sqlite was moved, if one was
};

class Repository {
 public:
  // Opens the repository in DIR and removes what an interrupted write of its own left. With
  // `create`, makes a new one when DIR is absent or empty. Refuses (BadInput, DIR unchanged) a
  // folder that is not a repository, one whose index is missing (names `repo reindex`), and an
  // index.sqlite that is corrupt or not chimera's.
  static Result<Repository> open(const std::filesystem::path& dir, bool create);
  // Makes a new repository in DIR (absent or empty; with `adopt`, also a folder of other files,
  // which stay as they are). An existing repository is opened as it is.
  static Result<Repository> init(const std::filesystem::path& dir, bool adopt);
  // Rebuilds DIR/index.sqlite from the entry records in the entries' own glb files. A corrupt
  // index is moved aside (index.sqlite.corrupt-TIME), never deleted; a foreign one is refused.
  static Result<ReindexReport> reindex(const std::filesystem::path& dir);
  Repository(Repository&&) noexcept;
  Repository& operator=(Repository&&) noexcept;
  ~Repository();

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path glb_path(const std::string& name) const;

  // Adds the model as NAME.glb with its record, atomically. Fails if the name is taken or a file
  // NAME.glb that is not an entry is in DIR. The glb carries the record's provenance
  // (Metadata::entry) so that reindex can rebuild the row.
  Status add(const RiggedModel& model, const EntryRecord& record);
  // Indexes an entry file that is already in DIR (NAME.glb with its entry record) but not in the
  // index, as reindex does; the file is not changed.
  Status index_entry_file(const std::string& file_name);
  Status remove(const std::string& name);
  Result<std::vector<EntryRecord>> list() const;
  Result<std::optional<EntryRecord>> find(const std::string& name) const;
  Result<std::optional<EntryRecord>> find_by_source_hash(const std::string& hash) const;
  // The entry's model; its Metadata::entry is cleared so that models made from it are no entries.
  Result<RiggedModel> load(const std::string& name) const;
  // Checks each entry against its file: present, hash, readable, counts, and the ingest invariants
  // (closed 2-manifold, normalized weights).
  Result<VerifyReport> verify() const;

  // A name that is a safe file stem: [A-Za-z0-9_.-], not starting with '.', at most 64 chars.
  static bool valid_name(const std::string& name);

 private:
  struct Db;
  Repository(std::filesystem::path dir, std::unique_ptr<Db> db);
  static Result<Repository> open_index(const std::filesystem::path& dir, const std::filesystem::path& index,
                                       bool create);
  void insert_rows(const EntryRecord& rec, const std::string& glb_hash);  // inside a transaction; throws
  std::filesystem::path dir_;
  std::unique_ptr<Db> db_;
};

}  // namespace chimera::repo
