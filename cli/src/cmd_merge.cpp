// probekit merge: joins the part files of a distributed bake (probekit bake --shard I/N) into the
// world the single-process bake writes, byte for byte, and a merged bake log. Thin glue over
// probekit::bake (shard.h, publish.h) and the .probes writer; docs/distributed.md is the manual.
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cancel_signals.h"
#include "cli_args.h"
#include "command_registry.h"
#include "probekit/bake/publish.h"
#include "probekit/bake/shard.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;

struct MergeOptions {
  std::vector<std::string> parts;
  std::string output;
  std::string log;
  bool no_log = false;
  bool no_check_maps = false;
};

fs::path folder_of(const fs::path& file) { return file.has_parent_path() ? file.parent_path() : fs::path("."); }

// A world must not name maps that are not beside it (the shards write them beside the world
// they were told about; copy them here first when the shards ran elsewhere).
void check_maps_present(const ProbeWorld& world, const fs::path& folder) {
  for (const EnvironmentMap& m : world.environment_maps) {
    const fs::path map = folder / m.path;
    if (!fs::is_regular_file(map)) {
      throw ToolError(map.string(),
                      "the merged world refers to this environment map, which is not there: copy the "
                      "shards' maps beside the world, or pass --no-check-maps");
    }
  }
}

// The world and its log, published together (publish.h).
void publish_merged(const MergeOptions& o, const bake::MergedBake& merged, const fs::path& log_path) {
  const fs::path output(o.output);
  bake::Publication publication(output.stem().string());
  ProbesWriteOptions write_options;
  write_options.encoding = merged.encoding;
  value_or_throw(
      publication.stage(output, [&](const fs::path& p) { return write_probes_file(p, merged.world, write_options); }));
  if (!o.no_log) value_or_throw(publication.stage_text(log_path, merged.log_json));
  value_or_throw(publication.commit());
  bake::remove_unreferenced_maps(output, merged.world);
}

int run_merge(const MergeOptions& o) {
  const fs::path output(o.output);
  const fs::path out_dir = folder_of(output);
  if (!fs::is_directory(out_dir)) throw ToolError(o.output, "the folder " + out_dir.string() + " does not exist");
  if (fs::is_directory(output)) throw ToolError(o.output, "is a folder, not a world file");
  const fs::path log_path = o.log.empty() ? fs::path(output).replace_extension(".bake.json") : fs::path(o.log);
  std::vector<NamedPath> inputs;
  for (const std::string& part : o.parts) inputs.push_back({"the part " + part, part});
  check_outputs({{"-o", o.output}, {"--log", o.no_log ? std::string() : log_path.string()}}, inputs);
  const bake::OutputLock lock = value_or_throw(bake::OutputLock::acquire(output));
  std::atomic<bool> cancel{false};
  const CancelSignalGuard cancel_signals(cancel);

  std::vector<bake::ShardPart> parts;
  parts.reserve(o.parts.size());
  for (const std::string& p : o.parts) parts.push_back(value_or_throw(bake::read_shard_part_file(p)));
  const bake::MergedBake merged = value_or_throw(bake::merge_shard_parts(parts, o.parts, o.output));
  if (!o.no_check_maps) check_maps_present(merged.world, out_dir);
  if (cancel.load()) return report_cancelled("merge", o.output);
  publish_merged(o, merged, log_path);
  std::printf("merged %zu parts: %zu volumes, %zu probes, %zu environment maps\n", parts.size(),
              merged.world.volumes.size(), merged.world.probe_count(), merged.world.environment_maps.size());
  std::printf("wrote %s (%s)", o.output.c_str(), to_string(merged.encoding));
  if (!o.no_log) std::printf(", log %s", log_path.string().c_str());
  std::printf("\n");
  return 0;
}

const CommandRegistration kMergeCommand(51, [](CLI::App& app, int& exit_code) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Join the part files of a distributed bake (probekit bake --shard I/N) into the world the single bake "
      "writes, byte for byte, with a merged bake log");
  cmd->footer(
      "Give every part of one bake, in any order. Parts from different bakes (scene, volumes, sky, settings or seed),\n"
      "missing or repeated shards and damaged files are refused with the file named. docs/distributed.md.");
  cmd->add_option("parts", o->parts, "the part files (.part), one per shard")->required();
  cmd->add_option("-o,--output", o->output,
                  "world file to write (.probes); the shards' environment maps must be in its folder")
      ->required();
  cmd->add_option("--log", o->log, "merged bake log to write (default: the output with the extension .bake.json)");
  cmd->add_flag("--no-log", o->no_log, "write no merged log");
  cmd->add_flag(
      "--no-check-maps", o->no_check_maps,
      "do not require the environment maps the world names to be beside it (e.g. they are uploaded elsewhere)");
  cmd->callback([o, &exit_code]() { exit_code = run_merge(*o); });
});

}  // namespace
}  // namespace probekit::cli
