// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What a folder is, before a repository is opened or made in it: the check that keeps chimera from
// taking over (and cleaning up) a folder of somebody else's files. Reads only; changes nothing.
#include <filesystem>
#include <string>
#include <vector>

namespace chimera::repo {

enum class FolderKind {
  Absent,         // no such path: a repository may be made there
  Empty,          // an empty directory: likewise
  Repository,     // has index.sqlite
  EntriesNoIndex, // no index.sqlite, but entry files written by chimera (an index lost or deleted)
  Foreign,        // a non-empty directory that is not a repository (the user's files)
  NotDirectory,   // a file or something else that is not a directory
};

struct FolderState {
  FolderKind kind = FolderKind::Absent;
  std::vector<std::string> entry_files;  // NAME.glb files that carry their own entry record
  int other_files = 0;                   // everything else in the folder
};

FolderState inspect_folder(const std::filesystem::path& dir);

// True when FILE is a glb whose scene extras hold the entry record of an entry named after the
// file's stem (what Repository::add writes). Reads only the glb's JSON chunk.
bool is_entry_file(const std::filesystem::path& file);

// The one line (after "DIR: ") that says why a repository cannot be opened or made in a folder of
// this kind, and what to do; empty for the kinds where it can.
std::string folder_refusal(const std::filesystem::path& dir, const FolderState& s, bool create);

}  // namespace chimera::repo
