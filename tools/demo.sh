#!/usr/bin/env bash
# The main job on a generated demo take (README): installs what is missing, builds,
# synthesizes a stereo take from a real CMU motion clip over a real photo, calibrates
# the cameras from the take's calibration points, replays the take through the board's
# pipeline, and prints the accuracy against ground truth and where the pictures are.
#   tools/demo.sh [TAKE_DIR]     (default build/demo-take)
set -euo pipefail
cd "$(dirname "$0")/.."
take=${1:-build/demo-take}
bash tools/deps.sh host
cmake --preset host >/dev/null
cmake --build --preset host -j "$(nproc)" --target mocapi mocapi-synth
bin=build/host
echo "== synthesizing $take: CMU clip 02_05 (punch), photo backdrop, 640x480, 60 fps, 300 frames"
"$bin/tools/synth/mocapi-synth" -o "$take" --bvh 002_05 --background coffee --frames 300 \
  --calib-points 24 --exposure-drift 0.1 --seed 1 -q
echo "== calibrating from $take/calib_points.csv"
"$bin/firmware/mocapi" calibrate "$take" | tail -n 9
echo "== replaying"
"$bin/firmware/mocapi" replay "$take" --overlay "$take/overlay" --overlay-every 15 \
  --plot "$take/trajectories.svg"
