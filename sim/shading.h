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

// A texture and its mip levels: each level half the one before (at least 1 texel a side), its
// texels the mean of the 2 x 2 they cover, averaged in linear light and sRGB-encoded again.
struct MipTexture {
  std::vector<cv::Mat3b> levels;  // levels[0] is the texture itself (shared, not copied)
};
MipTexture BuildMipTexture(const cv::Mat3b& bgr);

// Trilinear lookup at level of detail `lod` (log2 of the footprint in level-0 texels): at lod <= 0
// exactly SampleTexture on level 0; between levels, the two nearest blended.
Eigen::Vector3f SampleTextureLod(const MipTexture& texture, const Eigen::Vector2f& uv, float lod);

// Linear RGB albedo of a triangle at barycentric (b1, b2) (Embree's hit.u, hit.v: the point is
// (1 - b1 - b2) v0 + b1 v1 + b2 v2): base colour factor times texture. With `mips` (one per scene
// texture) and footprint_m > 0, the side of the surface patch a sample stands for, the texture is
// filtered over it (mip-mapped), and *footprint_texels (if given) set to its side in texels (0
// without a texture); else point-sampled. texel_density: the triangle's TexelDensity, if the caller
// keeps them (< 0: worked out here).
Eigen::Vector3f SurfaceAlbedo(const Scene& scene, const Mesh& mesh, int triangle, float b1,
                              float b2, const std::vector<MipTexture>* mips = nullptr,
                              float footprint_m = 0.f, float* footprint_texels = nullptr,
                              float texel_density = -1.f);

// Texels of the mesh's texture per metre on one triangle (0: no texture, or a degenerate
// triangle): how a footprint in metres becomes a mip level.
float TexelDensity(const Scene& scene, const Mesh& mesh, int triangle);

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
