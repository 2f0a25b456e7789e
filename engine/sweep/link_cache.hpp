#pragma once
// Link reuse across the cases of a sweep (docs/SWEEP.md, "Link reuse"): the CSR links of a
// discretisation are built once, written to a cache file in a folder, and read by every
// later case whose particles and link options are the same.
//
// The key is a hash of exactly what build_links reads: the particle positions and areas
// (bytes) and the link options (kernel shape and support, gradient correction, flaws, flaw
// links kept). A case with another material, boundary value, seed, coupling or stage plan
// has the same key; one with another spacing, domain, hole, flaw, support or kernel does
// not. A file found under the key is taken only when its stored inputs equal the case's
// byte for byte and its checksum holds, so the links a case gets are those build_links
// would give it, bit for bit; a damaged or mismatched file is rebuilt and replaced.
//
// Writers: the first case to miss takes an exclusive flock on KEY.lock, builds, writes
// KEY.links through a temporary file and a rename; cases that wait on the lock then read
// the file. Without working flock (some network filesystems) two cases may build the same
// links; the rename keeps the file whole either way.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "engine/links/links.hpp"

namespace htmsph::sweep {

/// The 64-bit key of build_links' inputs (FNV-1a over the 8-byte words of their bytes).
std::uint64_t link_key(std::span<const double> X, std::span<const double> Y, std::span<const double> area,
                       const LinkOptions& options);

/// What cached_links did, for the case's log.
struct LinkCacheUse {
  std::filesystem::path file;  // DIR/KEY.links
  bool built = false;          // true: built here (a miss, or a damaged file); false: read
  std::string note;            // why a file found was not taken ("" when none was)
  double seconds = 0;          // wall time of the build or the read
};

/// The links of these inputs: read from `dir` (created when missing) when it holds them,
/// else built with build_links and written there. Throws what build_links throws, and
/// std::runtime_error naming the file when the folder or the file cannot be written.
Links cached_links(const std::filesystem::path& dir, std::span<const double> X, std::span<const double> Y,
                   std::span<const double> area, const LinkOptions& options, LinkCacheUse* use = nullptr);

}  // namespace htmsph::sweep
