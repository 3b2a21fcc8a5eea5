#!/usr/bin/env bash
# Set up a Debian 12 machine for building and testing unidyn. Idempotent: does only what is missing.
#
#   bash scripts/setup.sh             as root: installs missing Debian packages, then the Pinocchio venv
#   source scripts/setup.sh           the same, and leaves UNIDYN_PINOCCHIO_PREFIX exported in your shell
#
# Environment:
#   UNIDYN_NO_PINOCCHIO=1   skip the Python venv (no Pinocchio cross-checks; UNIDYN_PINOCCHIO_PREFIX is empty)
#   UNIDYN_VENV=<dir>       the venv to use or create (default: <repo>/.venv)
#   UNIDYN_PYTHON=<python>  the interpreter that creates the venv (default: /usr/bin/python3, else python3)
#
# Exports UNIDYN_REPO, UNIDYN_PINOCCHIO_PREFIX (the pin wheel's cmeel.prefix, holding Pinocchio's C++
# library and CMake config), for `cmake -DUNIDYN_PINOCCHIO_PREFIX="$UNIDYN_PINOCCHIO_PREFIX"`, and
# UNIDYN_PLOT_PYTHON (the venv's Python, with matplotlib for scripts/plot-schur.py and SciPy for
# tests/cli/sim_vs_pinocchio.py; empty without the venv).
set -euo pipefail

UNIDYN_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export UNIDYN_REPO

unidyn_setup_die() {
  echo "setup.sh: error: $*" >&2
  exit 1
}

# ---- Debian packages -------------------------------------------------------------------------------------
unidyn_setup_packages=(build-essential cmake ninja-build pkg-config libeigen3-dev catch2 libbenchmark-dev
                       liburdfdom-dev libsundials-dev nlohmann-json3-dev python3 python3-venv python3-pip git
                       ca-certificates)
if command -v dpkg-query >/dev/null 2>&1; then
  unidyn_setup_missing=()
  for unidyn_setup_pkg in "${unidyn_setup_packages[@]}"; do
    if [[ "$(dpkg-query -W -f='${Status}' "$unidyn_setup_pkg" 2>/dev/null || true)" != "install ok installed" ]]; then
      unidyn_setup_missing+=("$unidyn_setup_pkg")
    fi
  done
  if ((${#unidyn_setup_missing[@]})); then
    if [[ "$(id -u)" -ne 0 ]]; then
      unidyn_setup_die "missing Debian packages: ${unidyn_setup_missing[*]}
  run this script as root, or install them with:
  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${unidyn_setup_missing[*]}"
    fi
    echo "setup.sh: installing ${unidyn_setup_missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update
    apt-get install -y --no-install-recommends "${unidyn_setup_missing[@]}"
  else
    echo "setup.sh: Debian packages present" >&2
  fi
else
  echo "setup.sh: warning: dpkg-query not found (not Debian?); not checking system packages" >&2
fi

# ---- Pinocchio (pin wheel), matplotlib and SciPy in a Python venv -------------------------------------------
UNIDYN_PINOCCHIO_PREFIX=""
UNIDYN_PLOT_PYTHON=""
if [[ "${UNIDYN_NO_PINOCCHIO:-0}" == "1" ]]; then
  echo "setup.sh: UNIDYN_NO_PINOCCHIO=1, skipping the Pinocchio venv" >&2
else
  unidyn_setup_venv="${UNIDYN_VENV:-$UNIDYN_REPO/.venv}"
  unidyn_setup_py="$unidyn_setup_venv/bin/python"
  if [[ ! -x "$unidyn_setup_py" ]]; then
    unidyn_setup_base_py="${UNIDYN_PYTHON:-}"
    if [[ -z "$unidyn_setup_base_py" ]]; then
      if [[ -x /usr/bin/python3 ]]; then unidyn_setup_base_py=/usr/bin/python3; else unidyn_setup_base_py=python3; fi
    fi
    echo "setup.sh: creating the venv $unidyn_setup_venv with $unidyn_setup_base_py" >&2
    "$unidyn_setup_base_py" -m venv "$unidyn_setup_venv" || unidyn_setup_die "could not create the venv $unidyn_setup_venv"
  fi
  # installed, importable and the pinned versions? (example-robot-data 6 ships data only, no Python module)
  unidyn_setup_check='
import sys
from importlib.metadata import version
import pinocchio, matplotlib, scipy
sys.exit(0 if version("pin") == "4.1.0" and version("example-robot-data") == "6.0.0" and
         version("matplotlib") == "3.11.2" and version("scipy") == "1.17.1" else 1)'
  if "$unidyn_setup_py" -c "$unidyn_setup_check" >/dev/null 2>&1; then
    echo "setup.sh: pin 4.1.0, example-robot-data 6.0.0, matplotlib 3.11.2 and scipy 1.17.1 present in" \
      "$unidyn_setup_venv" >&2
  else
    echo "setup.sh: installing pin 4.1.0, example-robot-data 6.0.0, matplotlib 3.11.2 and scipy 1.17.1 into" \
      "$unidyn_setup_venv" >&2
    "$unidyn_setup_py" -m pip install --disable-pip-version-check pin==4.1.0 example-robot-data==6.0.0 \
      matplotlib==3.11.2 scipy==1.17.1 ||
      unidyn_setup_die "pip install into $unidyn_setup_venv failed"
    "$unidyn_setup_py" -c "$unidyn_setup_check" || unidyn_setup_die "pinocchio is still not importable from $unidyn_setup_venv"
  fi
  # The wheels install their C++ side under <site-packages>/cmeel.prefix.
  UNIDYN_PINOCCHIO_PREFIX="$("$unidyn_setup_py" -c '
import os, sysconfig
paths = sysconfig.get_paths()
for key in ("platlib", "purelib"):
    prefix = os.path.join(paths[key], "cmeel.prefix")
    if os.path.isdir(os.path.join(prefix, "lib", "cmake", "pinocchio")):
        print(prefix)
        break')"
  [[ -n "$UNIDYN_PINOCCHIO_PREFIX" ]] ||
    unidyn_setup_die "no cmeel.prefix with lib/cmake/pinocchio in the site-packages of $unidyn_setup_venv"
  UNIDYN_PLOT_PYTHON="$unidyn_setup_py"
fi
export UNIDYN_PINOCCHIO_PREFIX UNIDYN_PLOT_PYTHON
echo "UNIDYN_PINOCCHIO_PREFIX=$UNIDYN_PINOCCHIO_PREFIX"
