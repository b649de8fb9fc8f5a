// The ray caster against closed-form geometry: floors, box faces, projector shadows.
#include "sim/raycaster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>

#include "core/analytic_scene.h"
#include "core/plane_detector.h"
#include "sim/gltf_loader.h"
#include "tests/testing/meshes.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

using test::Box;
using test::Quad;

Mesh Floor() { return test::Floor(60.f); }

TEST(RayCaster, FloorDepthMatchesTheClosedForm) {
  Scene scene;
  scene.meshes = {Floor()};
  const RayCaster caster(scene);
  for (double h : {0.3, 0.7, 1.2}) {
    for (double pitch : {5.0, 20.0, 45.0}) {
      const CastResult r = caster.Cast(kK, CameraPose::FromRig(h, pitch).WorldFromCamera());
      const double phi = pitch * M_PI / 180;
      int checked = 0;
      for (int v = 0; v < kK.height; ++v) {
        const double denominator = (v - kK.cy) * std::cos(phi) + kK.fy * std::sin(phi);
        for (int u = 0; u < kK.width; u += 5) {
          const double z = h * kK.fy / denominator;
          if (denominator <= 0 || z > 30) {
            EXPECT_TRUE(r.depth(v, u) == 0.f || r.depth(v, u) > 25) << u << "," << v;
            continue;
          }
          ASSERT_NEAR(r.depth(v, u), z, 1e-4) << h << " m, " << pitch << " deg, " << u << "," << v;
          ASSERT_EQ(r.labels(v, u), ToByte(Label::kGround));
          ++checked;
        }
      }
      EXPECT_GT(checked, 5000);
    }
  }
}

TEST(RayCaster, RolledFloorMatchesTheGroundPlane) {
  Scene scene;
  scene.meshes = {Floor()};
  const RayCaster caster(scene);
  for (double roll : {-20.0, 12.0}) {
    const CastResult r = caster.Cast(kK, CameraPose::FromRig(0.6, 25, roll).WorldFromCamera());
    const GroundPlane plane = GroundPlane::FromPose(0.6, 25, roll, kK);
    for (int v = 0; v < kK.height; v += 3) {
      for (int u = 0; u < kK.width; u += 3) {
        const double s = plane.InverseDepth(u, v);
        if (s <= 1.0 / 25) continue;  // beyond 25 m the floor quad ends
        ASSERT_NEAR(r.depth(v, u), 1.0 / s, 1e-4 + 1e-5 / s) << roll << " " << u << "," << v;
      }
    }
  }
}

TEST(RayCaster, BoxFaceAtItsExactDepthWithEdgesWithinAPixel) {
  // Camera level at 0.5 m; a box face at z = 2 m spanning x in [-0.4, 0.3], y in [0, 0.8].
  Scene scene;
  scene.meshes = {Floor(), Box({-0.4f, 0.f, 2.f}, {0.3f, 0.8f, 2.5f}, Label::kObstacle)};
  const RayCaster caster(scene);
  const CastResult r = caster.Cast(kK, CameraPose::FromRig(0.5, 0).WorldFromCamera());
  // World x is camera -x (x right = world left), world y up is camera -y.
  const double u_left = kK.cx - 0.3 * kK.fx / 2.0, u_right = kK.cx + 0.4 * kK.fx / 2.0;
  const double v_top = kK.cy - 0.3 * kK.fy / 2.0, v_bottom = kK.cy + 0.5 * kK.fy / 2.0;
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      const bool inside = u > u_left + 1 && u < u_right - 1 && v > v_top + 1 && v < v_bottom - 1;
      const bool outside = u < u_left - 1 || u > u_right + 1 || v < v_top - 1 || v > v_bottom + 1;
      if (inside) {
        ASSERT_NEAR(r.depth(v, u), 2.0, 1e-4) << u << "," << v;
        ASSERT_EQ(r.labels(v, u), ToByte(Label::kObstacle));
      } else if (outside) {
        ASSERT_NE(r.labels(v, u), ToByte(Label::kObstacle)) << u << "," << v;
      }
    }
  }
}

TEST(RayCaster, ProjectorShadowLiesLeftOfTheBoxWithTheDisparityWidth) {
  // A box face at 1.5 m in front of a wall at 3 m: the projector, 7.5 cm to the camera's right,
  // cannot see a strip of wall f b (1/1.5 - 1/3) = 14.5 px wide beside the box's left edge.
  Scene scene;
  scene.meshes = {Box({-0.2f, 0.f, 1.5f}, {0.2f, 1.5f, 1.8f}, Label::kObstacle),
                  Quad({-5, -5, 3}, {5, -5, 3}, {5, 5, 3}, {-5, 5, 3}, Label::kObstacle)};
  const RayCaster caster(scene);
  CastOptions options;
  options.projector_offset_m = 0.075;
  const CastResult r = caster.Cast(kK, CameraPose::FromRig(0.75, 0).WorldFromCamera(), options);
  const int v = static_cast<int>(kK.cy);
  int shadow = 0, first = -1, last = -1;
  for (int u = 0; u < kK.width; ++u) {
    if (r.shadow(v, u) == 0) continue;
    ++shadow;
    if (first < 0) first = u;
    last = u;
    EXPECT_EQ(r.depth(v, u), 0.f);
  }
  const double expected = kK.fx * 0.075 * (1 / 1.5 - 1 / 3.0);
  EXPECT_NEAR(shadow, expected, 1.0);
  // The box spans u in cx +- 0.2 f / 1.5; the shadow ends at its left edge.
  const double box_left = kK.cx - 0.2 * kK.fx / 1.5;
  EXPECT_NEAR(last, box_left, 1.5);
  EXPECT_LT(first, box_left);
  // Without a projector offset there is no shadow.
  EXPECT_EQ(
      cv::countNonZero(caster.Cast(kK, CameraPose::FromRig(0.75, 0).WorldFromCamera()).shadow), 0);
}

TEST(RayCaster, NoReturnMaterialsAndRangeLimitsKeepTheLabel) {
  Scene scene;
  scene.meshes = {Floor(), Box({-0.3f, 0.f, 1.5f}, {0.3f, 0.5f, 2.f}, Label::kObstacle)};
  scene.materials.push_back(Material{});
  scene.materials[0].no_return = true;
  scene.meshes[1].material = 0;
  const RayCaster caster(scene);
  CastOptions options;
  options.min_range_m = 0.5;
  options.max_range_m = 4.0;
  const CastResult r = caster.Cast(kK, CameraPose::FromRig(0.6, 20).WorldFromCamera(), options);
  int box = 0, far = 0;
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      if (r.labels(v, u) == ToByte(Label::kObstacle)) {
        ++box;
        ASSERT_EQ(r.depth(v, u), 0.f);
        ASSERT_EQ(r.no_return(v, u), 255);
      } else if (r.labels(v, u) == ToByte(Label::kGround) && r.depth(v, u) == 0.f) {
        ++far;
      } else if (r.depth(v, u) > 0) {
        ASSERT_GE(r.depth(v, u), 0.5f);
        ASSERT_LE(r.depth(v, u), 4.0f);
      }
    }
  }
  EXPECT_GT(box, 1000);
  EXPECT_GT(far, 1000);  // floor beyond 4 m: labelled, no reading
}

TEST(RayCaster, AgreesWithTheAnalyticRenderer) {
  // core's closed-form frames and the Embree frames of the same boxes agree pixel for pixel.
  AnalyticScene analytic;
  analytic.boxes = {{{-0.7, 0.0, 1.5}, {-0.35, 0.3, 1.8}}, {{0.25, 0.0, 2.1}, {0.7, 0.45, 2.5}}};
  analytic.max_range_m = 100;
  Scene scene;
  scene.meshes = {Floor()};
  for (const AnalyticBox& b : analytic.boxes) {
    scene.meshes.push_back(Box(b.min.cast<float>(), b.max.cast<float>(), Label::kObstacle));
  }
  const RayCaster caster(scene);
  const CameraPose pose = CameraPose::FromRig(0.6, 25, 7);
  const AnalyticFrame expected = RenderAnalytic(analytic, pose, kK);
  const CastResult r = caster.Cast(kK, pose.WorldFromCamera());
  int differ = 0;
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      if (expected.depth(v, u) > 0 && expected.depth(v, u) < 25 &&
          std::abs(r.depth(v, u) - expected.depth(v, u)) > 1e-3f) {
        ++differ;
      }
    }
  }
  // Only silhouette pixels, where the two intersect a pixel centre ray on either side of an edge.
  EXPECT_LT(differ, 50);
}

TEST(RayCaster, RejectsInconsistentMeshes) {
  Scene scene;
  scene.meshes = {Floor()};
  scene.meshes[0].labels.pop_back();
  EXPECT_THROW(RayCaster{scene}, std::invalid_argument);
  scene.meshes = {Floor()};
  scene.meshes[0].triangles[0] = {0, 1, 9};
  EXPECT_THROW(RayCaster{scene}, std::invalid_argument);
  scene.meshes = {Floor()};
  scene.meshes[0].material = 3;
  EXPECT_THROW(RayCaster{scene}, std::invalid_argument);
}

class GltfFloor : public test::TempDirTest {};

TEST_F(GltfFloor, LoadedSceneRendersTheClosedFormFloor) {
  // A 100 m floor quad in a .gltf + .bin, placed 0.2 m up by its node; the scene's floor_y says so.
  const float half = 50.f;
  const float positions[] = {-half, 0, -half, half, 0, -half, half, 0, half, -half, 0, half};
  const std::uint16_t indices[] = {0, 2, 1, 0, 3, 2};
  {
    std::ofstream bin(Path("floor.bin"), std::ios::binary);
    bin.write(reinterpret_cast<const char*>(positions), sizeof positions);
    bin.write(reinterpret_cast<const char*>(indices), sizeof indices);
  }
  WriteText("floor.gltf", R"({
    "asset": {"version": "2.0"}, "scene": 0,
    "scenes": [{"nodes": [0], "extras": {"floor_y": 0.2}}],
    "nodes": [{"mesh": 0, "translation": [0, 0.2, 0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"uri": "floor.bin", "byteLength": 60}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 4,
                   "min": [-50, 0, -50], "max": [50, 0, 50]},
                  {"bufferView": 1, "componentType": 5123, "type": "SCALAR", "count": 6}]
  })");
  const Scene scene = LoadGltfScene(Path("floor.gltf"));
  ASSERT_EQ(scene.TriangleCount(), 2u);
  const RayCaster caster(scene);
  CameraPose pose = CameraPose::FromRig(0.8, 30);  // 0.8 m above y = 0, so 0.6 m above this floor
  const CastResult r = caster.Cast(kK, pose.WorldFromCamera());
  const double h = 0.6, phi = 30 * M_PI / 180;
  for (int v = 0; v < kK.height; v += 4) {
    const double z = h * kK.fy / ((v - kK.cy) * std::cos(phi) + kK.fy * std::sin(phi));
    if (z <= 0 || z > 40) continue;
    for (int u = 0; u < kK.width; u += 4) {
      ASSERT_NEAR(r.depth(v, u), z, 1e-4) << u << "," << v;
      ASSERT_EQ(r.labels(v, u), ToByte(Label::kGround));
    }
  }
}

}  // namespace
}  // namespace floorbench::sim
