#!/usr/bin/env python3
# Writes recipes/mono_virtual_plane.json and recipes/mono_turns.json: drives made of straights and
# circular arcs. Waypoints sit half a frame step off the frames (0, then 0.01, 0.03, ... m at
# 0.3 m/s and 15 fps), so every frame lies mid-segment and the heading turns by the same amount
# each frame (DriveWaypoints faces along the segment a frame is on).
#   python3 scenes/mono_recipes.py
import json
import math
import os
import re

STEP = 0.3 / 15  # metres a frame


def drive(start, segments):
    """segments: (length_m, radius_m); radius > 0 turns left (+yaw), < 0 right, None is straight."""

    def position(s):
        x, z, yaw = start[0], start[1], 0.0
        for length, radius in segments:
            ds = min(s, length)
            if radius is None:
                x, z = x + ds * math.sin(yaw), z + ds * math.cos(yaw)
            else:
                turn = ds / radius
                chord = 2 * radius * math.sin(turn / 2)
                x, z = x + chord * math.sin(yaw + turn / 2), z + chord * math.cos(yaw + turn / 2)
                yaw += turn
            s -= ds
            if s <= 0:
                break
        return x, z

    total = sum(length for length, _ in segments)
    stations = [0.0] + [STEP / 2 + k * STEP for k in range(int((total - STEP / 2) / STEP) + 1)]
    return [position(s) for s in stations]


def recipe(name, description, scene, seed, pitch_deg, frames, start, segments):
    return {"name": name, "description": description, "sensor": "kinect", "seed": seed,
            "ground_only": False,
            "shots": [{"scene": scene,
                       "rig": {"height_m": 0.6, "pitch_deg": pitch_deg, "roll_deg": 0},
                       "frames": frames,
                       "trajectory": {"type": "waypoints", "waypoints": drive(start, segments),
                                      "speed_mps": 0.3, "fps": 15}}]}


def write(r, path):
    def number(c):  # fixed point to a micrometre, never an exponent
        t = ("%.6f" % c).rstrip("0")
        return t + "0" if t.endswith(".") else t

    trajectory = r["shots"][0]["trajectory"]
    trajectory["waypoints"] = ["@%s, %s@" % (number(x), number(z))
                               for x, z in trajectory["waypoints"]]
    text = re.sub(r'"@(.*?)@"', r"[\1]", json.dumps(r, indent=2))  # one waypoint a line
    with open(path, "w") as f:
        f.write(text + "\n")


here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "recipes")
write(recipe("mono_virtual_plane",
             "The virtual-plane trap: 50 RGB frames at 15 fps of the robot driving 1 m towards a "
             "checkered wall, curving gently left; the wall carries more corners than the carpet",
             "poster_wall", 7, 22, 50, (0.0, 0.0), [(1.05, 6.0)]),
      os.path.join(here, "mono_virtual_plane.json"))
write(recipe("mono_turns",
             "Monocular pairs through an S-bend: 90 RGB frames at 15 fps of the robot turning left, "
             "then right over the office's textured floor, between obstacles",
             "office", 8, 25, 90, (0.0, -1.0), [(0.2, None), (0.55, 1.0), (1.1, -1.0)]),
      os.path.join(here, "mono_turns.json"))
