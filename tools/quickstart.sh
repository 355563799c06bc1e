#!/usr/bin/env bash
# The default job: install what is missing, build, and run the quick campaign
# on all local cores (a master rank plus one worker per core).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
tools/install_python.sh   # the vibrobed Python package (vibrobed-report, vibrobed-plot) for /usr/bin/python3
tools/build.sh
source tools/env.sh
mkdir -p out
archive="out/quick-$(date +%Y%m%d-%H%M%S).h5"
ranks=$(( $(nproc) + 1 ))
echo "quickstart: mpirun -n $ranks build/src/app/vibrobed sweep campaigns/quick.toml --out $archive" >&2
code=0
mpirun -n "$ranks" build/src/app/vibrobed sweep campaigns/quick.toml --out "$archive" || code=$?
build/src/app/vibrobed status "$archive"
/usr/bin/python3 -m vibrobed report "$archive" --out "${archive%.h5}-report" || true  # = vibrobed-report
exit "$code"
