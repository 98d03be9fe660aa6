#!/usr/bin/env bash
# Installs every Debian 12 package the SAEGT mission service needs (build, tests, later DDS,
# planning and geometry work). Skips what is already installed; runs `apt-get update` once, and
# only when something is missing. Needs root (or sudo) only when it has something to install.
#
#   deploy/install-deps.sh            install what is missing
#   deploy/install-deps.sh --check    list what is missing, exit 1 if anything is
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libfoonathan-memory-dev libtinyxml2-dev libssl-dev
  libompl-dev libboost-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  libpng-dev libcairo2-dev zlib1g-dev libzstd-dev
  libwebsocketpp-dev libboost-system-dev
  libsystemd-dev libgdal-dev gdal-bin help2man dpkg-dev fakeroot bash-completion systemd
  openssl iproute2 nftables tcpdump
  clang libclang-rt-14-dev
  python3 python3-numpy libopenblas0-pthread
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
# Node.js and npm run the third-party Foxglove and MCAP clients in the tests. A machine may have
# them from elsewhere (NodeSource, nvm); Debian's packages only when there is no npm at all.
if ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi

if [[ "${1:-}" == "--check" ]]; then
  if ((${#missing[@]})); then
    echo "missing: ${missing[*]}"
    exit 1
  fi
  echo "all ${#packages[@]} packages present"
  exit 0
fi

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "install-deps: need root to install: ${missing[*]} (run as root or install sudo)" >&2
    exit 2
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
