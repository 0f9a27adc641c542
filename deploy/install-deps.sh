#!/usr/bin/env bash
# Installs every Debian 12 package the project needs; idempotent (installs only
# what is missing, and runs apt-get update only when something is).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev coinor-libipopt-dev libompl-dev
  libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev
  libspdlog-dev libcli11-dev nlohmann-json3-dev
  openssl libssl-dev  # DDS Security: deploy/security/make-fleet-pki.sh, credential checks
  iproute2 nftables  # deploy/netfault.sh: network namespaces, veth, packet loss
  tcpdump  # deploy/security/wire-check.sh: what the wire shows (label security)
  cyclonedds-dev cyclonedds-tools  # the Cyclone DDS agent (agents/cyclone, its tests; idlc): docs/interop.md
  libcpp-httplib-dev  # the daemon's live web view (--http): docs/operations.md
  libsqlite3-dev  # the daemon's goal journal (--journal): docs/operations.md
  python3  # the browser test's driver (tests/browser)
  chromium  # the web view's browser test (headless; label browser)
)
# Optional, only for deploy/fuzz.sh (libFuzzer needs clang), which passes --fuzz.
FUZZ_PACKAGES=(clang-15 libfuzzer-15-dev)
if [ "${1:-}" = "--fuzz" ]; then PACKAGES+=("${FUZZ_PACKAGES[@]}"); fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
