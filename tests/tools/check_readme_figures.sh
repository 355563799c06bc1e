#!/usr/bin/env bash
# The README's figures are current: a fresh run of the (deterministic) quick
# campaign gives exactly the aggregates the figures were drawn from
# (docs/figures/quick_aggregates.json, vibrobed.studies.readme_figures).
# Usage: check_readme_figures.sh VIBROBED SOURCE_DIR WORK_DIR
set -euo pipefail
vibrobed=$1 root=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
timeout 800 mpirun -n 3 "$vibrobed" sweep "$root/campaigns/quick.toml" --out "$work/quick.h5" --progress-interval 30 \
  || [[ $? == 4 ]]  # 4: complete with failed cases, which the figures show too
cd "$root/tools"
"${VIBROBED_PYTHON:-/usr/bin/python3}" -m vibrobed.studies.readme_figures "$work/quick.h5" --figures "$root/docs/figures" --check
