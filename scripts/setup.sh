#!/usr/bin/env bash
# Idempotent set-up for a fresh machine that has only Rust, gcc and Python.
# Installs the system packages that sundials-sys (cmake, bindgen/libclang) needs and iproute2
# (the network namespaces of the Dask cluster test), the clippy component (with rustup),
# and, with --python, the Python venv used by the FMPy tests and examples.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

need_apt=()
for pkg in cmake libclang1-14 libclang-common-14-dev iproute2; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    need_apt+=("$pkg")
  fi
done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing ${need_apt[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_apt[@]}"
fi

# clippy, for run-tests.sh's lint step: a rustup component of the active toolchain (there is no
# rust-toolchain file: the default toolchain, which must be at least the workspace's
# rust-version). Without rustup, clippy comes with the system's Rust or not at all.
if command -v rustup >/dev/null 2>&1; then
  if ! rustup component list --installed 2>/dev/null | grep -q '^clippy'; then
    echo "setup: adding the clippy component (rustup component add clippy)" >&2
    rustup component add clippy
  fi
elif ! cargo clippy --version >/dev/null 2>&1; then
  echo "setup: no rustup and no cargo clippy; install clippy with this Rust, else run-tests.sh skips the lint step" >&2
fi

if [ "${1:-}" = "--python" ]; then
  venv="$here/.venv"
  if [ ! -x "$venv/bin/python" ]; then
    echo "setup: creating Python venv in $venv" >&2
    python3 -m venv "$venv"
  fi
  if ! "$venv/bin/python" -c "import fmpy, numpy, scipy, matplotlib, dask.distributed" 2>/dev/null; then
    "$venv/bin/pip" install -q -r "$here/scripts/requirements.txt"
  fi
fi
