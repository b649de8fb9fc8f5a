// The named scene presets, written as specs (only what differs from the defaults) and parsed
// like a user's file, so they pass the same checks. The robot starts at the origin facing +z
// with its camera about 0.6 m up, pitched down about 20 degrees: it sees the floor from about
// 0.65 m, so the content sits at z = 0.8-4 m and the origin's surroundings are kept clear.
#include <nlohmann/json.hpp>

#include "core/types.h"
#include "sim/scenegen/scenegen.h"

namespace floorbench::sim {
namespace {

using Json = nlohmann::json;

Json Lights() {
  return Json::array(
      {{{"name", "sun"},
        {"type", "directional"},
        {"direction", {0.3, -1.0, 0.5}},
        {"intensity", 3.0}},
       {{"name", "lamp"}, {"type", "point"}, {"position", {0.0, 2.3, 2.5}}, {"intensity", 15.0}}});
}

Json LabClutter() {
  return {
      {"description",
       "A cluttered lab (the depth paper's Fig. 3a): a table, a chair, a shelf, 12 random boxes "
       "and bins, absorbing and specular patches (black case, black mat, steel bin, glass panel)"},
      {"objects",
       {{{"type", "room"}, {"center", {0.0, 2.5}}, {"size", {7.0, 9.0}}},
        {{"type", "table"},
         {"name", "bench"},
         {"position", {1.9, 3.4}},
         {"yaw_deg", 90},
         {"top_size", {1.6, 0.7}},
         {"height_m", 0.8}},
        {{"type", "chair"}, {"position", {1.1, 3.2}}, {"yaw_deg", 90}},
        {{"type", "box"},
         {"name", "shelf"},
         {"position", {-3.0, 3.6}},
         {"size", {0.4, 1.8, 1.6}},
         {"texture", "wood"}},
        {{"type", "box"},
         {"name", "black_case"},
         {"position", {-0.9, 1.5}},
         {"size", {0.5, 0.35, 0.4}},
         {"yaw_deg", 15},
         {"material", "absorbing"},
         {"texture", "plain"},
         {"color", {0.05, 0.05, 0.06}}},
        {{"type", "cylinder"},
         {"name", "steel_bin"},
         {"position", {0.75, 1.4}},
         {"radius_m", 0.18},
         {"height_m", 0.55},
         {"material", "specular"},
         {"texture", "plain"},
         {"color", {0.78, 0.79, 0.82}}},
        {{"type", "rug"},
         {"name", "black_mat"},
         {"position", {-0.2, 2.3}},
         {"size", {0.8, 0.6}},
         {"material", "absorbing"},
         {"color", {0.07, 0.07, 0.08}}},
        {{"type", "wall"},
         {"name", "glass_panel"},
         {"position", {-1.0, 5.0}},
         {"width_m", 1.6},
         {"height_m", 2.0},
         {"thickness_m", 0.02},
         {"material", "specular"},
         {"texture", "plain"},
         {"color", {0.70, 0.80, 0.85}}},
        {{"type", "scatter"},
         {"name", "clutter"},
         {"count", 12},
         {"area", {-2.8, 1.0, 2.8, 6.0}},
         {"min_gap_m", 0.3},
         {"absorbing_fraction", 0.15},
         {"specular_fraction", 0.1}}}},
      {"lights", Lights()}};
}

Json Office() {
  return {
      {"description", "An office: two desks with chairs and a monitor, a cabinet, a bin, a shelf"},
      {"objects",
       {{{"type", "room"},
         {"center", {0.0, 2.5}},
         {"size", {6.0, 8.0}},
         {"texture", "carpet"},
         {"color", {0.35, 0.38, 0.45}}},
        {{"type", "table"},
         {"name", "desk1"},
         {"position", {-1.2, 2.7}},
         {"top_size", {1.4, 0.7}},
         {"height_m", 0.74}},
        {{"type", "box"},
         {"name", "monitor"},
         {"position", {-1.2, 0.74, 2.85}},
         {"size", {0.55, 0.35, 0.05}},
         {"texture", "plain"},
         {"color", {0.08, 0.08, 0.09}}},
        {{"type", "chair"}, {"name", "chair1"}, {"position", {-1.2, 2.1}}},
        {{"type", "table"},
         {"name", "desk2"},
         {"position", {1.6, 3.4}},
         {"yaw_deg", 90},
         {"top_size", {1.2, 0.6}},
         {"height_m", 0.74}},
        {{"type", "chair"}, {"name", "chair2"}, {"position", {1.0, 3.4}}, {"yaw_deg", 90}},
        {{"type", "box"},
         {"name", "cabinet"},
         {"position", {2.6, 1.6}},
         {"size", {0.5, 1.1, 0.45}},
         {"yaw_deg", 90},
         {"texture", "plain"},
         {"color", {0.60, 0.62, 0.64}}},
        {{"type", "cylinder"},
         {"name", "bin"},
         {"position", {0.4, 2.0}},
         {"radius_m", 0.15},
         {"height_m", 0.35}},
        {{"type", "box"},
         {"name", "bookshelf"},
         {"position", {-1.0, 6.0}},
         {"size", {1.8, 1.9, 0.35}}}}},
      {"lights", Lights()}};
}

Json CorridorNarrow() {
  return {{"description", "A corridor 1 m wide with a small box in it, closed 10.5 m ahead"},
          {"objects",
           {{{"type", "floor"}, {"center", {0.0, 5.0}}, {"size", {3.0, 14.0}}},
            {{"type", "corridor"}, {"position", {0.0, -1.0}}, {"width_m", 1.0}, {"length_m", 11.5}},
            {{"type", "wall"},
             {"name", "end"},
             {"position", {0.0, 10.5}},
             {"width_m", 1.2},
             {"height_m", 2.2}},
            {{"type", "box"}, {"position", {0.2, 2.8}}, {"size", {0.3, 0.4, 0.3}}}}},
          {"lights", Lights()}};
}

Json StairsDown() {
  return {{"description",
           "Stairs down in front of the robot: 8 steps of 0.17 x 0.28 m from z = 1.4 m, 1.2 m "
           "wide, through a hole in the floor"},
          {"objects",
           {{{"type", "room"}, {"center", {0.0, 2.5}}, {"size", {5.0, 8.0}}},
            {{"type", "stairs_down"}, {"position", {0.0, 1.4}}, {"width_m", 1.2}, {"steps", 8}},
            {{"type", "box"}, {"position", {1.5, 2.0}}, {"size", {0.4, 0.6, 0.4}}}}},
          {"lights", Lights()}};
}

Json WallOnly() {
  return {
      {"description", "A textured wall 1 m in front of the robot (close-range depth)"},
      {"objects",
       {{{"type", "floor"}, {"center", {0.0, 1.5}}, {"size", {6.0, 6.0}}, {"texture", "carpet"}},
        {{"type", "wall"}, {"position", {0.0, 1.0}}, {"width_m", 4.0}, {"height_m", 2.5}}}},
      {"lights", Lights()}};
}

Json TableEdge() {
  return {{"description",
           "The robot on a large table top (floor_y = 0.75) whose edge is 1.5 m ahead; the room's "
           "floor below is a drop-off"},
          {"floor_y", 0.75},
          {"objects",
           {{{"type", "room"},
             {"center", {0.0, 2.0}},
             {"size", {8.0, 10.0}},
             {"y", 0.0},
             {"texture", "wood"}},
            {{"type", "table"},
             {"name", "big_table"},
             {"position", {0.0, 0.0, 0.0}},
             {"top_size", {2.4, 3.0}},
             {"height_m", 0.75},
             {"top_thickness_m", 0.04},
             {"leg_thickness_m", 0.06},
             {"overhang_m", 0.1},
             {"color", {0.75, 0.72, 0.66}}},
            {{"type", "box"}, {"position", {-0.7, 0.9}}, {"size", {0.3, 0.25, 0.3}}},
            {{"type", "chair"}, {"position", {0.6, 0.0, 2.1}}, {"yaw_deg", 180}}}},
          {"lights", Lights()}};
}

Json Ramp() {
  return {{"description",
           "A ramp rising 0.2 m over 2 m from z = 1.2 m, labelled ground: not the floor plane"},
          {"objects",
           {{{"type", "floor"}, {"center", {0.0, 2.5}}, {"size", {6.0, 8.0}}},
            {{"type", "ramp"},
             {"position", {0.0, 1.2}},
             {"width_m", 1.2},
             {"length_m", 2.0},
             {"rise_m", 0.2}},
            {{"type", "box"}, {"position", {1.4, 2.5}}, {"size", {0.4, 0.5, 0.4}}}}},
          {"lights", Lights()}};
}

Json CheckerboardFloor() {
  return {
      {"description",
       "A 9 x 6 checkerboard of 0.1 m squares on the floor centred 1.6 m ahead, for calibrating "
       "a monocular camera's rotation"},
      {"objects",
       {{{"type", "floor"},
         {"center", {0.0, 2.5}},
         {"size", {6.0, 8.0}},
         {"texture", "carpet"},
         {"color", {0.55, 0.55, 0.55}}},
        {{"type", "checkerboard"},
         {"position", {0.0, 1.6}},
         {"rows", 6},
         {"cols", 9},
         {"square_m", 0.1}}}},
      {"lights", Lights()}};
}

struct Preset {
  const char* name;
  Json (*spec)();
};

const Preset kPresets[] = {{"lab_clutter", &LabClutter},
                           {"office", &Office},
                           {"corridor_narrow", &CorridorNarrow},
                           {"stairs_down", &StairsDown},
                           {"wall_only", &WallOnly},
                           {"table_edge", &TableEdge},
                           {"ramp", &Ramp},
                           {"checkerboard_floor", &CheckerboardFloor}};

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const Preset& p : kPresets) names.emplace_back(p.name);
  return names;
}

SceneSpec PresetSpec(const std::string& name) {
  for (const Preset& p : kPresets) {
    if (name != p.name) continue;
    Json j = p.spec();
    j["name"] = name;
    return ParseSceneSpec(j, "preset " + name);
  }
  std::string known;
  for (const Preset& p : kPresets) known += (known.empty() ? "" : ", ") + std::string(p.name);
  throw OptionError("preset", "unknown preset '" + name + "' (one of " + known + ")");
}

}  // namespace floorbench::sim
