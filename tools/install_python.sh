#!/usr/bin/env bash
# Installs the vibrobed Python package (tools/vibrobed: reader, figures,
# vibrobed-report, vibrobed-plot) for Debian's python3, from this checkout,
# without network: its dependencies (h5py, numpy, matplotlib, pandas, xarray)
# and setuptools are Debian packages (tools/install_deps.sh).
# Idempotent: nothing happens when the installed package equals the sources
# (the files of tools/vibrobed; after changing only tools/pyproject.toml, e.g. an
# entry point, force it with: pip uninstall vibrobed, then run this again).
#
#   tools/install_python.sh [PYTHON]     # default /usr/bin/python3; a venv's python works too
#
# Debian 12 marks its python3 "externally managed" (PEP 668): pip then needs
# --break-system-packages, which is safe here because --no-deps installs
# nothing but vibrobed itself (to /usr/local as root, else to ~/.local).
set -euo pipefail
cd "$(dirname "$0")/.."
python=${1:-/usr/bin/python3}

# The installed package directory, looked up away from the source tree, and only
# when it is this interpreter's own install: a venv made with
# --system-site-packages also sees the system's copy, which must not count.
installed_dir() {
  (cd / && env -u PYTHONPATH "$python" -c '
import importlib.util as u, os, site, sys, sysconfig
s = u.find_spec("vibrobed")
d = s.submodule_search_locations[0] if s else ""
own = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
if sys.prefix == sys.base_prefix:
    own.add(site.getusersitepackages())
    own.update(site.getsitepackages())
print(d if d and os.path.realpath(os.path.dirname(d)) in {os.path.realpath(p) for p in own} else "")
' 2>/dev/null) || true
}
dir=$(installed_dir)
if [[ -n $dir && $(realpath "$dir") != $(realpath tools/vibrobed) ]] &&
   diff -rq -x __pycache__ tools/vibrobed "$dir" >/dev/null 2>&1; then
  exit 0  # up to date
fi

flags=(--no-build-isolation --no-deps --no-index --quiet --disable-pip-version-check)
if "$python" -c 'import sys; sys.exit(sys.prefix != sys.base_prefix)'; then  # not a venv
  stdlib=$("$python" -c 'import sysconfig; print(sysconfig.get_path("stdlib"))')
  [[ -e $stdlib/EXTERNALLY-MANAGED ]] && flags+=(--break-system-packages)
  if [[ $(id -u) -eq 0 ]]; then flags+=(--root-user-action=ignore); else flags+=(--user); fi
fi
# Build from a copy: pip's in-tree build would leave build/ and *.egg-info in tools/.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp -r tools/pyproject.toml tools/README.md "$tmp"/
cp -r tools/vibrobed "$tmp"/vibrobed
find "$tmp" -name __pycache__ -prune -exec rm -rf {} +
echo "install_python: installing vibrobed into $("$python" -c 'import sys; print(sys.prefix)') (${flags[*]})" >&2
"$python" -m pip install "${flags[@]}" "$tmp"
