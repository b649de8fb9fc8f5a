// floorbench experiment paper: the depth paper's experiments on our datasets. Renders (or
// reuses) the recipe datasets, evaluates every method on each, and draws the report.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/depth_io.h"
#include "core/types.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/methods.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::vector<std::string> kDatasets = {"dataset1", "dataset2", "dataset3", "dataset4"};

// A dataset folder that is complete: dataset make writes sequence.json last.
bool Complete(const fs::path& folder) { return fs::is_regular_file(folder / "sequence.json"); }

void MakeIfMissing(const std::string& name, const fs::path& folder, const ExperimentArgs& args) {
  if (Complete(folder)) {
    std::printf("reusing %s\n", folder.string().c_str());
    return;
  }
  if (fs::exists(folder)) fs::remove_all(folder);  // an interrupted run's leftovers
  DatasetArgs make;
  make.name = name;
  make.out = folder.string();
  make.scenes = args.scenes;
  make.frames = args.frames;
  make.scale = args.scale;
  RunDatasetMake(make);
}

std::string Python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

}  // namespace

int RunExperiment(const ExperimentArgs& args) {
  if (args.name != "paper") throw InputError("experiment: only 'paper' is defined");
  const fs::path out(args.out);
  if (fs::exists(out) && !fs::is_empty(out) && !fs::is_regular_file(out / "experiment.json")) {
    throw InputError(args.out + ": exists and holds something else (choose a new folder)");
  }
  const fs::path data = args.data.empty() ? out / "data" : fs::path(args.data);
  fs::create_directories(out / "eval");
  const auto start = std::chrono::steady_clock::now();
  Json runs = Json::array();
  for (const std::string& name : kDatasets) {
    const fs::path folder = data / name;
    MakeIfMissing(name, folder, args);
    for (const std::string& method : MethodNames()) {
      // dataset4 mixes rigs: one A1 reference cannot serve it, as in the paper.
      if (method == "a1" && name == "dataset4") continue;
      const fs::path report = out / "eval" / (name + "_" + method);
      if (fs::exists(report)) fs::remove_all(report);
      EvalArgs eval;
      eval.dataset = folder.string();
      eval.method = method;
      eval.out = report.string();
      RunEval(eval);
      runs.push_back({{"dataset", name}, {"method", method}, {"report", report.string()}});
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Json experiment = {{"experiment", "paper"},     {"data", fs::absolute(data).string()},
                           {"frames_cap", args.frames}, {"scale", args.scale},
                           {"seconds", seconds},        {"runs", runs}};
  WriteTextAtomic(experiment.dump(2) + "\n", (out / "experiment.json").string());
  const std::string script = std::string(FLOORBENCH_TOOLS_DIR) + "/report.py";
  const std::string command = Python() + " " + script + " " + out.string();
  if (std::system(command.c_str()) != 0) {
    throw InputError(out.string() + ": the evaluation is done, but drawing the report failed (" +
                     command + "; needs python3-matplotlib)");
  }
  std::printf("experiment paper: %.0f s; report in %s\n", seconds,
              fs::absolute(out / "report.md").string().c_str());
  return 0;
}

}  // namespace floorbench::cli
