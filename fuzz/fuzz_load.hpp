// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What every importer target does with one input: the bytes become a file with the format's
// extension (load_model picks readers by content and extension, as for the CLI), then the same
// calls as `chimera inspect FILE`. A crash, sanitizer report, uncaught exception or timeout is
// the finding; a returned error is the expected outcome for malformed bytes.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"

namespace chimera::fuzz {

// One file per process and extension, in the fuzzer's temp dir: parallel jobs (-jobs=N) must not
// read each other's inputs.
inline std::filesystem::path scratch_file(const char* ext) {
  const char* tmp = std::getenv("TMPDIR");
  return std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
         ("chimera-fuzz-" + std::to_string(::getpid()) + "." + ext);
}

inline int load_bytes(const std::uint8_t* data, std::size_t size, const char* ext, io::LoadOptions opts = {}) {
  const std::filesystem::path p = scratch_file(ext);
  {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  // Sibling .cfg lookups would read files beside the scratch file that the input cannot control.
  opts.sibling_animations = false;
  auto r = io::load_model(p, opts);
  if (r) {
    const Mesh& mesh = r->mesh;
    if (mesh.F.rows()) (void)analyze_topology(mesh.F, mesh.num_vertices());
  } else if (r.error().message.empty()) {
    // Every refusal must say why (the CLI prints it as the one error line).
    std::fprintf(stderr, "load_model returned an error without a message\n");
    std::abort();
  }
  return 0;
}

}  // namespace chimera::fuzz
