// floorbench live: a detector on every frame of a sensor (OpenNI2, libfreenect), a recording, a
// dataset or the simulator; floorbench play: a recording (.oni or folder) through the same loop.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "core/depth_io.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/live_loop.h"
#include "tools/floorbench/recipes.h"
#include "tools/floorbench/sim_source.h"

namespace floorbench::cli {
namespace {

struct LiveArgs {
  std::string source;
  std::string method = "a2";
  std::string reference, options_file, intrinsics, scenes;
  ThresholdFlags threshold;
  std::vector<std::string> set;
  LiveOptions live;
  bool no_colour = false;
  double timeout_s = 3.0;
  std::string mode = "640x480@30";
};

// "640x480@30" into the source options.
void ParseMode(const std::string& mode, hw::SourceOptions* options) {
  char tail = 0;
  if (std::sscanf(mode.c_str(), "%dx%d@%d%c", &options->width, &options->height, &options->fps,
                  &tail) != 3) {
    throw InputError("--mode " + mode + ": expected WxH@FPS, e.g. 640x480@30");
  }
}

// Outputs may not overwrite the recording being played or each other.
void CheckOutputs(const LiveArgs& args) {
  const std::size_t colon = args.source.find(':');
  const std::string input =
      colon == std::string::npos ? args.source : args.source.substr(colon + 1);
  for (const std::string* out : {&args.live.record, &args.live.record_oni, &args.live.labels}) {
    if (SamePath(*out, input)) throw InputError(*out + ": an output names the input");
  }
  if (SamePath(args.live.record, args.live.labels)) {
    throw InputError(args.live.labels + ": --record and --labels name the same folder");
  }
}

int RunLiveCommand(const LiveArgs& args) {
  CheckOutputs(args);
  hw::SourceOptions options;
  options.intrinsics_path = args.intrinsics;
  options.colour = !args.no_colour;
  options.timeout_s = args.timeout_s;
  ParseMode(args.mode, &options);
  std::unique_ptr<hw::DepthSource> source =
      OpenAnySource(args.source, ScenesDir(args.scenes), options);
  const ConfiguredDetector detector =
      ConfigureDetector(args.method, FlagOverrides(args.options_file, args.threshold, args.set),
                        args.reference, source->Info().depth_intrinsics.height);
  const LiveSummary summary = RunLive(*source, detector, args.live);
  return FinishLive(*source, args.live, summary);
}

// The flags live and play share: the detector, the outputs, the frame budget.
void AddRunFlags(CLI::App* cmd, LiveArgs* args) {
  AddMethodOption(cmd, &args->method);
  cmd->add_option("--reference", args->reference, "A1 reference curve (floorbench calibrate)");
  AddThresholdOptions(cmd, &args->threshold);
  AddSetOption(cmd, &args->set);
  AddOptionsFileOption(cmd, &args->options_file);
  cmd->add_option("--frames", args->live.max_frames, "Stop after N frames (0: until the end)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--record", args->live.record,
                  "Record the frames to this new folder (docs/formats.md: recordings)");
  cmd->add_option("--labels", args->live.labels, "Write each frame's labels to this new folder");
  cmd->add_flag("--show", args->live.show, "Show the overlay in a window (q or Esc stops)");
  cmd->add_option("--intrinsics", args->intrinsics,
                  "Depth intrinsics file over the source's own (docs/formats.md)");
  cmd->add_flag("--no-colour", args->no_colour, "Do not open or record the colour stream");
}

}  // namespace

void AddLiveCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* live = app->add_subcommand(
      "live", "Segment every frame of a sensor, recording or the simulator as it arrives");
  LiveArgs& args = runner->Add(live, RunLiveCommand);
  live->add_option("--source", args.source,
                   "openni2[:URI] | oni:FILE | freenect[:N] | dataset:DIR | sim:RECIPE "
                   "(docs/hardware.md)")
      ->required();
  AddRunFlags(live, &args);
  live->add_option("--record-oni", args.live.record_oni,
                   "Record the OpenNI2 streams to this .oni file as well");
  live->add_option("--timeout", args.timeout_s, "Seconds without a frame before a device is lost")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  live->add_option("--mode", args.mode, "Depth video mode of a device, WxH@FPS")
      ->capture_default_str();
  live->add_option("--scenes", args.scenes, "Folder of bundled scenes and recipes (sim:)");

  CLI::App* play =
      app->add_subcommand("play", "Segment a recording (.oni file or folder) like a live run");
  LiveArgs& play_args = runner->Add(play, RunLiveCommand);
  play->add_option("recording", play_args.source,
                   "An .oni file, a recording folder (live --record) or a rendered dataset")
      ->required();
  AddRunFlags(play, &play_args);
  play->callback([&play_args] {
    // A bare path: the file's type says which source plays it.
    const bool oni = play_args.source.ends_with(".oni");
    play_args.source = (oni ? "oni:" : "dataset:") + play_args.source;
  });
}

}  // namespace floorbench::cli
