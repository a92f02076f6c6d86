#!/usr/bin/env bash
# Runs tools/viewer/e2e/headless.mjs; exits 77 (ctest: skipped) only when no Chromium exists.
# Usage: run_headless.sh CHROMIUM NODE HEADLESS_MJS MOCAPI TAKE OUTDIR NODE_MODULES
set -euo pipefail
chromium=$1 node=$2 script=$3 mocapi=$4 take=$5 out=$6 modules=$7
if [ -z "$chromium" ] || [ "$chromium" = "MOCAPI_CHROMIUM-NOTFOUND" ] || [ ! -x "$chromium" ]; then
	echo "viewer_headless: SKIPPED: no chromium found (apt-get install chromium; tools/deps.sh dev)"
	exit 77
fi
MOCAPI_NODE_MODULES=$modules exec "$node" "$script" --mocapi "$mocapi" --take "$take" --chromium "$chromium" --out "$out"
