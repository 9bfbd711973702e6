// Publishing a bake's outputs: the environment maps, atlases, the world (or a shard's part) and
// the bake log of one bake appear in their folders together, or not at all.
//
// How: every output is first written, complete, into a private staging folder beside its target
// (hidden: .<stem>.staging-<random>, one per target folder, so that each final rename stays
// inside one file system). commit() then renames them into place, the environment maps first
// and the other files in the order they were staged (a world is staged after its maps), so that
// no world ever names a map that is not beside it. Before a target is replaced, its previous
// file is kept as a hard link (or a copy) in the staging folder; if a rename fails, the renames
// already done are undone and the previous files put back, so a failure leaves the earlier
// outputs as they were. A Publication destroyed without a successful commit (a failed or
// cancelled bake) removes its staging folders with whatever was written into them.
//
// Durability: every staged file is synced to the disk (fsync) before the first rename, and each
// target folder after the last, so that once commit() returns the new set survives a power loss.
//
// A crash or power loss in the middle of commit() (its renames, a few system calls after the
// whole bake) can leave some targets new and some old; the hidden staging folder then stays
// behind, with the previous files in it. What still holds then: when the maps carry a tag
// (EnvMapBakeSettings::name_tag, which the commands set from the bake's fingerprint), a new
// bake's maps have names of their own and replace no file the previous world names, so the
// world at the path, old or new, always finds its own maps beside it; the log (and atlases),
// which no world names, can be one bake behind. remove_unreferenced_maps then clears the maps
// no world names any more.
//
// Two commands writing one output at once are kept apart by OutputLock (below), which the
// commands take before they start their work.
//
// Used by every command that writes a bake: bake, bake --shard, merge and demo. Not thread safe
// (one Publication per bake).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "probekit/bake/env_map.h"
#include "probekit/bake/path_tracer.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

// An exclusive claim on one output for as long as it lives, so that two commands writing it at
// once (two bakes to one -o) do not mix their files: the second fails at once, naming the output
// and the process that holds it. The claim is a flock(2) on a hidden file beside the target,
// .<name>.lock, holding the holder's process id, removed when the claim ends; the system
// releases the flock when the process ends, however it ends (a killed process leaves the file,
// which the next command simply locks). Local file systems and NFS (which maps flock to its
// byte-range locks) keep writers apart; file systems without locks fail the acquire, naming it.
class OutputLock {
 public:
  // Errors: io, naming target (held by another process, or the lock file cannot be created).
  static Result<OutputLock> acquire(const std::filesystem::path& target);
  // The claim on an output folder (a demo's, a report's), which needs no right to write beside
  // it: .probekit.lock inside it. The folder (and its parents) is made when missing, and removed
  // again with the claim when nothing was put in it.
  static Result<OutputLock> acquire_folder(const std::filesystem::path& folder);
  OutputLock(OutputLock&& other) noexcept;
  OutputLock& operator=(OutputLock&& other) noexcept;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();

 private:
  OutputLock(int fd, std::filesystem::path file) : fd_(fd), file_(std::move(file)) {}
  static Result<OutputLock> lock(const std::filesystem::path& target, const std::filesystem::path& file);
  void release();
  int fd_ = -1;
  std::filesystem::path file_;
  std::filesystem::path created_folder_;  // made by acquire_folder: removed with the claim if empty
};

// After a world is published at world_file: removes the files beside it that are environment
// maps of its stem (is_environment_map_file_name) and that `world` does not name, the maps of
// earlier bakes. Best effort: a file that cannot be removed stays.
void remove_unreferenced_maps(const std::filesystem::path& world_file, const ProbeWorld& world);

class Publication {
 public:
  // stem names the staging folders (the world's file stem: .<stem>.staging-<random>).
  explicit Publication(std::string stem);
  ~Publication();  // removes the staging folders and everything left in them
  Publication(const Publication&) = delete;
  Publication& operator=(const Publication&) = delete;

  // The staging folder for outputs bound for `folder`, created on first use. Errors: io.
  Result<std::filesystem::path> staging_folder(const std::filesystem::path& folder);

  // Writes target's staged copy by calling write(staged path) and adds target to the commit.
  // Errors (those of write, and io) name target, not the staged file.
  Status stage(const std::filesystem::path& target, const std::function<Status(const std::filesystem::path&)>& write);
  // stage() for a file of text, such as a bake log.
  Status stage_text(const std::filesystem::path& target, std::string_view text);

  // Adds maps that were written into staging_folder(folder) (bake_shard's map_folder) to the
  // commit, as folder / reference; their records then name those final files.
  void stage_maps(EnvMapBakeReport& maps, const std::filesystem::path& folder);

  // capture_environment_maps (env_map.h) with the maps written into the staging folder of
  // world_file's folder, then stage_maps: the world gains the references to the final names.
  // Errors name the final files; cancellation is an Error of kind cancelled.
  Result<EnvMapBakeReport> capture_environment_maps(const PathTracer& tracer,
                                                    std::span<const scene::VolumeDescription> volumes,
                                                    ProbeWorld& world, const std::filesystem::path& world_file,
                                                    const EnvMapBakeSettings& settings,
                                                    const std::atomic<bool>* cancel = nullptr);

  // The targets in the order commit() puts them in place.
  std::vector<std::filesystem::path> targets() const;

  // Renames every staged file into place (see the top of this file). Errors: io, naming the
  // target that could not be replaced; the earlier outputs are then as they were. Either way
  // nothing is left staged.
  Status commit();

 private:
  struct Staged {
    std::filesystem::path file;    // in a staging folder
    std::filesystem::path target;  // where commit() puts it
  };
  struct Placed;
  struct Folder {
    std::filesystem::path target;   // the folder outputs go to
    std::filesystem::path staging;  // its private staging folder
  };
  const Folder* find_folder(const std::filesystem::path& folder) const;
  Status place(const Staged& s, std::size_t n, std::vector<Placed>& done) const;
  Status sync_target_folders(const std::vector<Staged>& order) const;
  void remove_staging();

  std::string stem_;
  std::vector<Folder> folders_;
  std::vector<Staged> maps_;
  std::vector<Staged> files_;
};

}  // namespace probekit::bake
