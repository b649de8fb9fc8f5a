// floorbench noise-profile: a sensor model's depth noise against Nguyen et al.'s axial model.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "core/depth_io.h"
#include "sim/sensor_model.h"
#include "tools/floorbench/cli_options.h"
#include "tools/floorbench/commands.h"

namespace floorbench::cli {
namespace {

struct NoiseArgs {
  std::string sensor = "kinect", out;
  unsigned seed = 1;
};

int RunNoiseProfile(const NoiseArgs& args) {
  const sim::DepthSensorModel model = sim::ReadSensorModel(args.sensor);
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  std::ostringstream csv;
  csv.precision(9);
  csv << "z_m,sigma_sim_m,mean_sim_m,sigma_nguyen_m,step_m\n";
  std::printf("%8s %14s %16s %12s\n", "z (m)", "sim sigma (mm)", "Nguyen sigma (mm)", "step (mm)");
  for (double z = 0.6; z <= 4.41; z += 0.2) {
    // A fronto-parallel wall at z: every pixel one sample of the sensor's reading.
    sim::CastResult wall;
    wall.depth = DepthImage(k.height, k.width, static_cast<float>(z));
    wall.cos_incidence = cv::Mat1f(k.height, k.width, 1.f);
    const DepthImage depth = ApplySensorModel(wall, model, k, args.seed);
    cv::Scalar mean, sigma;
    cv::meanStdDev(depth, mean, sigma, depth > 0.f);
    const double nguyen = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    const double step = model.disparity_subpixel > 0
                            ? z * z / (model.disparity_subpixel * k.fx * model.baseline_m)
                            : 0.0;
    csv << z << ',' << sigma[0] << ',' << mean[0] << ',' << nguyen << ',' << step << '\n';
    std::printf("%8.2f %14.2f %16.2f %12.2f\n", z, 1e3 * sigma[0], 1e3 * nguyen, 1e3 * step);
  }
  if (!args.out.empty()) {
    WriteTextAtomic(csv.str(), args.out);
    std::printf("wrote %s\n", args.out.c_str());
  }
  return 0;
}

}  // namespace

void AddNoiseProfileCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "noise-profile", "Simulated depth noise of a sensor model against Nguyen et al.'s model");
  NoiseArgs& args = runner->Add(cmd, RunNoiseProfile);
  AddSensorOption(cmd, &args.sensor);
  cmd->add_option("--out", args.out, "CSV to write (z, simulated and Nguyen sigma)");
  cmd->add_option("--seed", args.seed, "Noise seed")->capture_default_str();
}

}  // namespace floorbench::cli
