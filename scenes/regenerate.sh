#!/usr/bin/env bash
# Regenerates the bundled scenes from their specs (seed 1) and their preview pictures.
#   bash scenes/regenerate.sh            # from the specs beside the scenes
#   bash scenes/regenerate.sh --presets  # from the built-in presets (rewrites the specs too)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${FLOORBENCH:-$here/../build/bin/floorbench}"
[[ -x "$bin" ]] || { echo "regenerate.sh: build floorbench first ($bin not found)" >&2; exit 2; }
scenes=(lab_clutter office corridor_narrow stairs_down wall_only table_edge ramp checkerboard_floor)
# Scenes that exist only as a spec here (no built-in preset): always from the spec.
spec_only=(poster_wall)
for name in "${scenes[@]}"; do
  if [[ "${1:-}" == "--presets" ]]; then
    "$bin" scenegen --preset "$name" --seed 1 --out "$here/$name.glb" --write-spec "$here/$name.json"
  else
    "$bin" scenegen --spec "$here/$name.json" --seed 1 --out "$here/$name.glb"
  fi
done
for name in "${spec_only[@]}"; do
  "$bin" scenegen --spec "$here/$name.json" --seed 1 --out "$here/$name.glb"
done
# Previews from where each scene is meant to be seen (the robot at the origin unless noted).
preview() { "$bin" preview --scene "$here/$1.glb" --out "$here/previews/$1.jpg" "${@:2}"; }
preview lab_clutter --height 0.6 --pitch 20
preview office --height 0.6 --pitch 20
preview corridor_narrow --height 0.6 --pitch 15
preview stairs_down --height 0.6 --pitch 25
preview wall_only --height 0.6 --pitch 10
preview table_edge --height 0.6 --pitch 25
preview ramp --height 0.6 --pitch 20
preview checkerboard_floor --height 0.6 --pitch 30
preview poster_wall --height 0.6 --pitch 22
