// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The chimera command line: each command's arguments, parsed in main.cpp (the only file that
// includes CLI11), and the function that runs it. Exit codes: 0 success, 2 bad input or usage,
// 1 internal failure. Failures print one line: "chimera: error: FILE: what is wrong".
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "chimera/core/status.hpp"

namespace chimera::app {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

// Prints the one-line error and returns the matching exit code.
int report(const Error& e);
// Prints "chimera: warning: FILE: message" for each warning a reader returned.
void warn(const std::string& file, const std::vector<std::string>& warnings);

struct InspectArgs {
  std::string file;
  std::vector<std::string> anims;
  bool json = false;
};
int run_inspect(const InspectArgs& a);

struct ConvertArgs {
  std::string in;
  std::string out;
  std::string pose;          // "CLIP@SECONDS", empty for the rest pose
  std::string units = "model";  // "model" or "mm"
  double height_mm = 0.0;
  std::vector<std::string> anims;
  bool json = false;
};
int run_convert(const ConvertArgs& a);

struct MergeArgs {
  std::string main;       // MAIN.glb
  std::string part_file;  // PART.glb
  std::string part;       // --part LABEL or family
  std::string onto;       // --onto LABEL or family (replace)
  std::string at;         // --at JOINT (insert)
  std::string transform;  // --transform s,rx,ry,rz,tx,ty,tz
  std::string out;
  bool json = false;
};
int run_merge(const MergeArgs& a);

struct IngestArgs {
  std::vector<std::string> files;
  std::string repo;
  std::string character_class = "auto";
  std::string name;
  bool reskin = false;
  std::vector<std::string> anims;
  bool json = false;
  bool quiet = false;
  // Inputs with more triangles are refused right after loading (0: no limit). Ingest needs about
  // 1 KB of memory per triangle and CPU time growing as n^1.34 (0.22 ms per triangle at 875k;
  // docs/HARDENING.md): 4M means ~4.5 GB and ~25 min of one core, beyond that it is hours.
  long max_triangles = 4'000'000;
  // For `repo init --adopt`: one entry name per file (else from --name or the file's stem), and
  // with `collect` the JSON results go there instead of to standard output.
  std::vector<std::string> names;
  nlohmann::json* collect = nullptr;
};
int run_ingest(const IngestArgs& a);

struct RepoArgs {
  std::string command;  // list, show, remove, verify, init, reindex
  std::string name;
  std::string repo;     // --repo DIR, or the DIR of init and reindex
  bool adopt = false;   // init --adopt: index the entry files and ingest the other models in DIR
  bool json = false;
};
int run_repo(const RepoArgs& a);

struct EvolveArgs {
  std::string repo;           // --repo DIR (a new run)
  std::string from;           // --from A,B,C: entry names, case and '_' insensitive
  std::string out;            // --out DIR (a new run)
  std::string continue_dir;   // --continue DIR (a run to extend)
  std::string select;         // --select 3,7: suggestion ids from the gallery / lineage.json
  int generations = 1;
  int count = 12;
  unsigned long long seed = 1;
  int threads = 2;
  bool json = false;
};
int run_evolve(const EvolveArgs& a);
struct ServeArgs {
  std::string repo;
  std::string host = "127.0.0.1";
  int port = 8080;   // 0: any free port (printed)
  std::string web;   // front end directory; default: the build's web/
  std::string data;  // bundled BVH motions (DIR/**.bvh); default: $CHIMERA_DATA_DIR, else the build's data/
  int max_upload_mb = 64;
  int workers = 1;
  bool json = false;
  // The studio's limits; defaults and reasons in app/server/studio.hpp and jobs.hpp
  // (docs/HARDENING.md lists them with the tests that hold them).
  long max_triangles = 4'000'000;  // as `chimera ingest --max-triangles`
  int job_timeout = 600;           // seconds a job may run (0: no limit)
  int max_queued = 8;              // jobs waiting for a worker; 429 past it
  double keep_hours = 24;          // finished jobs older than this are removed with their files (0: kept)
  std::string token;               // required off loopback; "auto": generated and printed
  std::vector<std::string> allow_hosts;  // more Host names clients may use
};
int run_serve(const ServeArgs& a);
struct AnimateArgs {
  std::string in;
  std::string clip;  // --clip NAME: carry clips with main playing NAME
  std::string bvh;   // --bvh FILE
  std::string gait;  // --gait walk|trot
  bool flap = false;
  bool survey = false;
  std::string out;
  bool json = false;
  // --max-stretch: the largest edge stretch (skinned / rest length) the new clip may reach at any
  // instant; above it the clip is an error, not a file. Default: SurfaceCheckOptions::max_stretch (8).
  double max_stretch = 8.0;
};
int run_animate(const AnimateArgs& a);

struct PosesArgs {
  std::string in;
  std::string clip;
  int samples = 8;
  std::string out;  // directory
  bool json = false;
};
int run_poses(const PosesArgs& a);
struct FabricateArgs {
  std::string input;
  std::string out;
  std::string clip;
  std::string poses_file;
  int pose_count = 3;
  std::string key_poses = "standing";  // standing | even
  double height_mm = 120.0;
  double clearance_mm = 0.4;
  double min_margin_mm = 1.0;
  std::vector<std::string> keep_joints;
  std::vector<std::string> joint_types;  // NAME=ball|hinge
  std::vector<int> drop_poses;
  std::string pins_file;  // {"JOINT": [[x,y,z],...]}
  bool json = false;
};
int run_fabricate(const FabricateArgs& a);

}  // namespace chimera::app
