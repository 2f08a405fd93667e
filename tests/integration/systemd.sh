#!/bin/sh
# SPDX-License-Identifier: MIT
#
# systemd/primd.service passes `systemd-analyze verify` (with ExecStart pointed at the primd
# just built, since /usr/bin/primd is not installed here) and scores an exposure of 2.0 or
# better on `systemd-analyze security --offline=true` (the threshold is in tenths). Skips
# (77) where systemd-analyze is missing. Usage: systemd.sh PRIMD SOURCE_ROOT OUT_DIR
set -eu
command -v systemd-analyze >/dev/null 2>&1 || { echo "no systemd-analyze: skipped"; exit 77; }
primd=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
mkdir -p "$3"
unit=$(cd "$3" && pwd)/primd.service
sed "s#^ExecStart=/usr/bin/primd#ExecStart=$primd#" "$2/systemd/primd.service" > "$unit"
systemd-analyze verify "$unit"
systemd-analyze security --offline=true --threshold=20 "$unit" | tail -n 1
