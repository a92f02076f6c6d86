#!/usr/bin/env bash
# Usage: check_bvh.sh MOCAPI NODE BVH_CHECK_MJS TAKE OUTDIR
set -euo pipefail
mocapi=$1 node=$2 check=$3 take=$4 out=$5
mkdir -p "$out"
"$mocapi" replay "$take" --csv "$out/poses.csv" --bvh "$out/take.bvh" --no-progress | grep '^bvh:'
exec "$node" "$check" "$out/take.bvh" "$out/poses.csv" "$take/mocapi.conf"
