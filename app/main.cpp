// SPDX-License-Identifier: GPL-3.0-or-later
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "cli.hpp"

namespace chimera::app {

int report(const Error& e) {
  std::fprintf(stderr, "chimera: error: %s\n", e.what().c_str());
  return e.kind == ErrorKind::BadInput ? kExitBadInput : kExitInternal;
}

void warn(const std::string& file, const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "chimera: warning: %s: %s\n", file.c_str(), w.c_str());
}

// `chimera serve`: its options into serve.
CLI::App* add_serve(CLI::App& app, ServeArgs& serve) {
  auto* cs = app.add_subcommand("serve", "Serve the studio, a web application over a repository, until Ctrl-C");
  cs->add_option("--repo", serve.repo, "Repository directory (created when missing)")->required();
  cs->add_option("--port", serve.port, "TCP port; 0 picks a free one")->check(CLI::Range(0, 65535));
  cs->add_option("--host", serve.host, "Address to bind (default loopback; any other address needs --token)");
  cs->add_option("--token", serve.token,
                 "Every API request must carry this token (Authorization: Bearer TOKEN, or the cookie the printed "
                 "address /?token=TOKEN sets); 'auto' generates one and prints it. Required off loopback");
  cs->add_option("--allow-host", serve.allow_hosts,
                 "A Host name clients may use besides loopback and this machine's addresses (repeatable)");
  cs->add_option("--web", serve.web, "Front end directory (default: the build's web/)");
  cs->add_option("--data", serve.data, "Directory whose **.bvh motions the creature view offers (default: $CHIMERA_DATA_DIR, else the build's data/)");
  cs->add_option("--max-upload-mb", serve.max_upload_mb, "Upload size limit in MiB")->check(CLI::Range(1, 4096));
  cs->add_option("--workers", serve.workers, "Threads running jobs (ingest)")->check(CLI::Range(1, 64));
  cs->add_option("--max-triangles", serve.max_triangles,
                 "Refuse uploads with more triangles than this (0: no limit; as chimera ingest)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cs->add_option("--job-timeout", serve.job_timeout, "Seconds a job may run before it is stopped (0: no limit)")
      ->capture_default_str()->check(CLI::Range(0, 7 * 24 * 3600));
  cs->add_option("--max-queued", serve.max_queued, "Jobs that may wait for a worker; more get 429")
      ->capture_default_str()->check(CLI::Range(1, 10000));
  cs->add_option("--keep-hours", serve.keep_hours,
                 "Finished jobs older than this are removed with their files (0: kept)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cs->add_flag("--json", serve.json, "Print the address as one JSON line once listening");
  return cs;
}

// `chimera animate`: its options into animate.
CLI::App* add_animate(CLI::App& app, AnimateArgs& animate) {
  auto* ca = app.add_subcommand("animate",
                                "Give a rigged creature a clip: with no motion flag its sources' clips carried over, else "
                                "a walk if it has legs, a wing flap if it has wings, a tail sway if it has a tail");
  ca->add_option("IN", animate.in, "Rigged model (.glb)")->required();
  auto* ac = ca->add_option("--clip", animate.clip, "Carry the sources' motion with the main body playing this clip");
  auto* ab = ca->add_option("--bvh", animate.bvh, "Retarget this BVH motion capture by joint label");
  auto* ag = ca->add_option("--gait", animate.gait, "Procedural gait: walk or trot")->check(CLI::IsMember({"walk", "trot"}));
  auto* af = ca->add_flag("--flap", animate.flap, "Procedural wing flap");
  auto* asv = ca->add_flag("--survey", animate.survey,
                           "Procedural standing motion: looks around and gestures, legs planted (a clip to print poses from)");
  ac->excludes(ab)->excludes(ag)->excludes(af)->excludes(asv);
  ab->excludes(ag)->excludes(af)->excludes(asv);
  ag->excludes(af)->excludes(asv);
  af->excludes(asv);
  ca->add_option("--out", animate.out, "Output file (.glb); the new clip is its first animation")->required();
  ca->add_option("--max-stretch", animate.max_stretch,
                 "Refuse a clip that stretches a mesh edge beyond this many times its rest length (default 8; the "
                 "bundled artist clips reach 6.2)")
      ->check(CLI::PositiveNumber);
  ca->add_flag("--json", animate.json,
               "Print what was made (mode, clip, duration, sources or legs, surface check, foot slip) as JSON");
  return ca;
}

// `chimera fabricate`: its options into fab.
CLI::App* add_fabricate(CLI::App& app, FabricateArgs& fab) {
  auto* cf = app.add_subcommand("fabricate", "Print files of a posable figure that stands in every pose: pieces with "
                                             "ball/hinge joints, a 3MF, posed previews and a report (mm, +Z up)");
  cf->add_option("IN", fab.input, "Rigged model (.glb)")->required();
  cf->add_option("--out", fab.out, "Output directory (replaced when it exists)")->required();
  auto* fclip = cf->add_option("--clip", fab.clip, "Clip whose key poses must stand (default: the first clip)");
  cf->add_option("--poses", fab.poses_file, "Poses file (JSON) instead of a clip")->excludes(fclip);
  cf->add_option("--pose-count", fab.pose_count, "Key poses sampled from the clip")->capture_default_str();
  cf->add_option("--key-poses", fab.key_poses,
                 "Which instants of the clip: standing (where the figure stands best, e.g. a gait's planted "
                 "frames) or even (evenly over the clip)")
      ->check(CLI::IsMember({"standing", "even"}))
      ->capture_default_str();
  cf->add_option("--height-mm", fab.height_mm, "Printed height")->capture_default_str();
  cf->add_option("--clearance-mm", fab.clearance_mm, "Gap between moving surfaces")->capture_default_str();
  cf->add_option("--min-margin-mm", fab.min_margin_mm,
                 "A pose stands when its centre of mass is at least this far inside its support polygon")
      ->capture_default_str();
  cf->add_option("--keep-joint", fab.keep_joints, "Keep this joint as a mechanical joint (repeatable)");
  cf->add_option("--joint", fab.joint_types, "Joint type override NAME=ball|hinge (repeatable)");
  cf->add_option("--drop-pose", fab.drop_poses, "Leave out pose K (0-based) from balancing (repeatable)");
  cf->add_option("--pins", fab.pins_file, "Pin directions per joint (JSON {\"JOINT\": [[x,y,z],...]}, model rest frame): they set the joint type");
  cf->add_flag("--json", fab.json, "Print the report as JSON");
  return cf;
}

}  // namespace chimera::app

int main(int argc, char** argv) {
  using namespace chimera::app;
  CLI::App app{"chimera: evolve, animate and fabricate rigged creatures"};
  app.set_version_flag("--version", "chimera 0.1.0");
  app.require_subcommand(1);

  InspectArgs inspect;
  auto* ci = app.add_subcommand("inspect", "Report topology, skeleton, weights and clips of a model file");
  ci->add_option("FILE", inspect.file, "Model file (glb, gltf, iqm, off, bvh, fbx, dae, x, obj, ply, stl)")->required();
  ci->add_option("--anims", inspect.anims, "Extra clip files to attach (IQM animations, BVH, glb)");
  ci->add_flag("--json", inspect.json, "Print the report as JSON");

  ConvertArgs convert;
  auto* cc = app.add_subcommand("convert", "Convert a model between formats (glb, gltf, obj, stl, 3mf out)");
  cc->add_option("IN", convert.in, "Input model file")->required();
  cc->add_option("OUT", convert.out, "Output file; its extension picks the format")->required();
  cc->add_option("--pose", convert.pose, "Pose the mesh at CLIP@SECONDS before writing");
  cc->add_option("--units", convert.units, "Output units: model (unchanged) or mm")
      ->check(CLI::IsMember({"model", "mm"}));
  cc->add_option("--height-mm", convert.height_mm, "With --units mm: scale so the model is this tall")
      ->check(CLI::PositiveNumber);
  cc->add_option("--anims", convert.anims, "Extra clip files to attach (IQM animations, BVH, glb)");
  cc->add_flag("--json", convert.json, "Print a summary of what was written as JSON");

  MergeArgs merge;
  auto* cm = app.add_subcommand("merge", "Merge a labelled part of one rigged model into another");
  cm->add_option("MAIN", merge.main, "Model that receives the part (a repository entry, .glb)")->required();
  cm->add_option("PART", merge.part_file, "Model the part comes from (a repository entry, .glb)")->required();
  cm->add_option("--part", merge.part, "Part label (head) or family (arm = arm.L + arm.R) to take from PART")
      ->required();
  auto* onto = cm->add_option("--onto", merge.onto, "Replace MAIN's part(s) of this label or family "
                                                    "(default: the --part label, when MAIN has it)");
  auto* at = cm->add_option("--at", merge.at, "Insert at this joint of MAIN instead, cutting its surface open");
  onto->excludes(at);
  cm->add_option("--transform", merge.transform,
                 "s,rx,ry,rz,tx,ty,tz: scale and Euler degrees about the seam, then a translation in MAIN's units, "
                 "applied after the automatic placement (mirrored for .R parts)");
  cm->add_option("--out", merge.out, "Output file (.glb)")->required();
  cm->add_flag("--json", merge.json, "Print the merge report, seam quality and counts as JSON");

  EvolveArgs evolve;
  auto* ce = app.add_subcommand("evolve",
                                "Evolve a set of repository entries into galleries of new rigged creatures "
                                "(replace, increase, combine, insert), or continue a run from selected suggestions");
  auto* e_repo = ce->add_option("--repo", evolve.repo, "Repository directory (a new run)");
  auto* e_from = ce->add_option("--from", evolve.from, "Initial set: entry names, comma separated (a new run)");
  auto* e_out = ce->add_option("--out", evolve.out, "Output directory, must not exist yet (a new run)");
  auto* e_cont = ce->add_option("--continue", evolve.continue_dir, "Continue the run in this output directory");
  ce->add_option("--select", evolve.select, "With --continue: ids of the suggestions you like, comma separated")
      ->needs(e_cont);
  ce->add_option("--generations", evolve.generations, "Generations to evolve (default 1)")->check(CLI::Range(1, 1000));
  ce->add_option("--count", evolve.count, "Suggestions per generation (default 12)")->check(CLI::Range(1, 1000));
  ce->add_option("--seed", evolve.seed, "Random seed; the same seed gives the same files (default 1)");
  ce->add_option("--threads", evolve.threads, "Merges run in parallel on this many threads (default 2)")
      ->check(CLI::Range(1, 64));
  ce->add_flag("--json", evolve.json, "Print the summary as JSON");
  e_cont->excludes(e_repo)->excludes(e_from)->excludes(e_out);

  IngestArgs ingest;
  auto* cg = app.add_subcommand("ingest",
                                "Process characters into a repository: watertight, normalized, rigged, labelled, "
                                "segmented (stops at the first file that fails; earlier entries stay)");
  cg->add_option("FILE", ingest.files, "Character files")->required();
  cg->add_option("--repo", ingest.repo, "Repository directory (created on the first entry)")->required();
  cg->add_option("--class", ingest.character_class, "Character class: auto, humanoid, quadruped or bird");
  cg->add_option("--name", ingest.name, "Entry name (one FILE only); default: the file's stem");
  cg->add_flag("--reskin", ingest.reskin, "Recompute the weights of rigged inputs by bone heat");
  cg->add_option("--anims", ingest.anims, "Extra clip files to attach (IQM animations, BVH, glb)");
  cg->add_flag("--json", ingest.json, "Print the ingest reports as JSON");
  cg->add_flag("--quiet", ingest.quiet, "No progress on the terminal");
  cg->add_option("--max-triangles", ingest.max_triangles,
                 "Refuse inputs with more triangles than this (0: no limit; see docs/HARDENING.md)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);

  RepoArgs repo_args;
  auto* cr = app.add_subcommand("repo", "List, show, remove or verify repository entries; init or reindex a repository");
  cr->require_subcommand(1);
  auto add_repo_opts = [&](CLI::App* sc) {
    sc->add_option("--repo", repo_args.repo, "Repository directory")->required();
    sc->add_flag("--json", repo_args.json, "Print as JSON");
  };
  auto* crl = cr->add_subcommand("list", "List the entries");
  add_repo_opts(crl);
  auto* crs = cr->add_subcommand("show", "Show one entry: joints with labels, parts, symmetry");
  crs->add_option("NAME", repo_args.name, "Entry name")->required();
  add_repo_opts(crs);
  auto* crm = cr->add_subcommand("remove", "Remove one entry");
  crm->add_option("NAME", repo_args.name, "Entry name")->required();
  add_repo_opts(crm);
  auto* crv = cr->add_subcommand("verify", "Check every entry against its file (exit 2 on a problem)");
  add_repo_opts(crv);
  auto* cri = cr->add_subcommand("init", "Make a repository in a new or empty folder (--adopt: of the models in it)");
  cri->add_option("DIR", repo_args.repo, "Repository directory")->required();
  cri->add_flag("--adopt", repo_args.adopt,
                "Adopt the folder's files: index chimera entry files, ingest other models as new entries "
                "(their files stay as they are)");
  cri->add_flag("--json", repo_args.json, "Print as JSON");
  auto* crx = cr->add_subcommand("reindex", "Rebuild a lost or corrupt index.sqlite from the entries' own files");
  crx->add_option("DIR", repo_args.repo, "Repository directory")->required();
  crx->add_flag("--json", repo_args.json, "Print as JSON");

  ServeArgs serve;
  auto* cs = add_serve(app, serve);
  AnimateArgs animate;
  auto* ca = add_animate(app, animate);
  PosesArgs poses;
  auto* cp = app.add_subcommand("poses", "Write N poses of a clip as posed .glb and .obj files plus poses.json");
  cp->add_option("IN", poses.in, "Rigged model (.glb)")->required();
  cp->add_option("--clip", poses.clip, "Clip to sample")->required();
  cp->add_option("--samples", poses.samples, "Number of poses, evenly spaced over the clip")->check(CLI::PositiveNumber);
  cp->add_option("--out", poses.out, "Output directory (created if missing)")->required();
  cp->add_flag("--json", poses.json, "Print a summary as JSON");
  FabricateArgs fab;
  auto* cf = add_fabricate(app, fab);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "chimera: error: %s (see chimera --help)\n", e.what());
    return kExitBadInput;
  }

  try {
    if (*ci) return run_inspect(inspect);
    if (*cc) return run_convert(convert);
    if (*cm) return run_merge(merge);
    if (*cg) return run_ingest(ingest);
    if (*ce) return run_evolve(evolve);
    if (*cs) return run_serve(serve);
    if (*ca) return run_animate(animate);
    if (*cp) return run_poses(poses);
    if (*cf) return run_fabricate(fab);
    if (*cr) {
      for (auto* sc : {crl, crs, crm, crv, cri, crx})
        if (*sc) repo_args.command = sc->get_name();
      return run_repo(repo_args);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chimera: error: internal failure: %s\n", e.what());
    return kExitInternal;
  }
  return kExitInternal;
}
