#!/usr/bin/env bash
# The README's first command: on a fresh Debian 12 (as root) installs what is missing, builds,
# and runs the quickstart case, then draws its plots.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
rm -rf out/quickstart
./build/bridgelb run cases/quickstart.toml --out out/quickstart
if [ -f tools/plot_run.py ]; then
  /usr/bin/python3 tools/plot_run.py out/quickstart
fi
echo "quickstart: results in out/quickstart (open out/quickstart/*.pvd in ParaView)"
