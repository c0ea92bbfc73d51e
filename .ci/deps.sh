#!/bin/sh
# Install the Debian packages ecodrive needs, when missing (README: Dependencies).
# As root: apt-get install. Otherwise: print the one line to run, and fail.
PKGS="gcc make pkg-config libncurses-dev libsqlite3-dev libxxhash-dev libinih-dev libcjson-dev libgsl-dev libcairo2-dev libcmocka-dev libunistring-dev libxml2-dev libpq-dev postgresql tmux valgrind man-db parallel jq faketime libicu-dev poppler-utils sqlite3 python3 xxhash"
# extra packages for one target (make fuzz: clang libclang-rt-14-dev)
[ $# -gt 0 ] && PKGS="$*"
missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
    echo "installing:$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null && apt-get install -y -qq $missing >/dev/null || {
        echo "apt-get failed; run: apt-get install -y$missing" >&2; exit 1; }
else
    echo "missing Debian packages; run as root:" >&2
    echo "  apt-get install -y$missing" >&2
    exit 1
fi
