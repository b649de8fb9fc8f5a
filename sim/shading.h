// What the RGB camera sees at a surface point: the material's albedo (texture through UVs) and
// the light arriving from each KHR_lights_punctual light. Pure functions, no Embree, so the
// closed forms are tested directly.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "sim/scene.h"

namespace floorbench::sim {

// sRGB transfer function (IEC 61966-2-1), both ways, on [0, 1].
float SrgbToLinear(float encoded);
float LinearToSrgb(float linear);

// Bilinear lookup with glTF's default REPEAT wrapping; uv (0, 0) is the image's top-left corner.
// Returns linear RGB (the texture is sRGB-encoded, as glTF's baseColorTexture is).
Eigen::Vector3f SampleTexture(const cv::Mat3b& bgr, const Eigen::Vector2f& uv);

// Linear RGB albedo of a triangle at barycentric (b1, b2) (Embree's hit.u, hit.v: the point is
// (1 - b1 - b2) v0 + b1 v1 + b2 v2): base colour factor times texture.
Eigen::Vector3f SurfaceAlbedo(const Scene& scene, const Mesh& mesh, int triangle, float b1,
                              float b2);

// One light as seen from a surface point.
struct LightSample {
  Eigen::Vector3d to_light = Eigen::Vector3d::Zero();  // unit, from the point to the light
  double distance_m = 0;  // to the light; infinity for a directional light
  Eigen::Vector3d irradiance = Eigen::Vector3d::Zero();  // lux on a surface facing the light
};
// Inverse-square falloff, KHR_lights_punctual's range window and spot cone attenuation.
LightSample SampleLight(const Light& light, const Eigen::Vector3d& p_in_world);

// The lights used when a scene brings none: an overhead key light tilted so objects cast visible
// shadows, and a weaker fill from the other side (lux).
std::vector<Light> DefaultLights();

}  // namespace floorbench::sim
