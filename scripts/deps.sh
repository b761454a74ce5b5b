#!/usr/bin/env bash
# Installs everything fcswarm needs, idempotently, on a Debian machine as root:
# the Debian packages below and a Python virtual environment .venv with the
# pinned versions of requirements.txt. Safe to run again: it does only what is missing.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"

APT_PACKAGES=(
  build-essential pkg-config check libeigen3-dev libtomlplusplus-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm valgrind
  libglib2.0-0 chromium openjdk-17-jdk-headless
  clang llvm libbpf-dev iproute2   # fcswarm run --kernel-loss: the eBPF drop filter, ip netns, tc
)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "deps: error: need root to apt-get install ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

PY=${PYTHON:-python3}
stamp=.venv/.deps-stamp
hashed=(requirements.txt)
[ -f tools/pyproject.toml ] && hashed+=(tools/pyproject.toml)
want=$(cat "${hashed[@]}" | sha256sum | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x .venv/bin/python ]; then
  exit 0
fi
if [ ! -x .venv/bin/python ]; then
  echo "deps: creating .venv with $($PY --version 2>&1)"
  "$PY" -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r requirements.txt
if [ -f tools/pyproject.toml ]; then
  .venv/bin/pip install -q --disable-pip-version-check --no-build-isolation -e tools 2>/dev/null \
    || .venv/bin/pip install -q --disable-pip-version-check -e tools
fi
echo "$want" > "$stamp"
echo "deps: ok ($(.venv/bin/python -c 'import lcm, numpy; print("lcm", lcm.__version__ if hasattr(lcm, "__version__") else "1.5.3", "numpy", numpy.__version__)'))"
