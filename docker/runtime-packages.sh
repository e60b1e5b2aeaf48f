#!/bin/sh
# Prints, one per line, the Debian packages that provide the shared libraries the given
# binaries load (ldd), so the image's runtime stage installs exactly those and no -dev
# package. Fails if a library is missing or belongs to no installed package.
# Use: docker/runtime-packages.sh /opt/gust/bin/gust_* > runtime-packages.txt
set -eu
[ $# -gt 0 ] || { echo "usage: $0 BINARY..." >&2; exit 2; }
libs=$(ldd "$@" 2>&1) || { echo "$0: ldd failed:" >&2; echo "$libs" >&2; exit 1; }
if echo "$libs" | grep -q "not found"; then
  echo "$0: unresolved libraries:" >&2
  echo "$libs" | grep "not found" >&2
  exit 1
fi
# "libfoo.so.1 => /lib/x86_64-linux-gnu/libfoo.so.1 (0x...)". dpkg records each file under
# the path its package ships (/lib or /usr/lib: merged /usr), and the loaded name may be a
# symlink (alternatives): ask for both names, each with and without /usr.
resolved=$(echo "$libs" | awk '$2 == "=>" && $3 ~ /^\// { print $3 }' | sort -u)
candidates=""
for lib in $resolved; do
  for p in "$lib" "$(readlink -f "$lib")"; do
    candidates="$candidates ${p#/usr} /usr${p#/usr}"
  done
done
# One query for all (dpkg -S is slow to start); paths no package ships are simply absent.
# shellcheck disable=SC2086
owners=$(dpkg -S $candidates 2>/dev/null || true)
for lib in $resolved; do
  found=0
  for p in "$lib" "$(readlink -f "$lib")"; do
    for q in "${p#/usr}" "/usr${p#/usr}"; do
      echo "$owners" | grep -q ": $q\$" && found=1
    done
  done
  [ "$found" = 1 ] || { echo "$0: no installed package ships $lib" >&2; exit 1; }
done
# "pkg:amd64: /path" or "pkg1:amd64, pkg2:amd64: /path" -> the package names.
echo "$owners" | sed 's/: \/.*//' | tr ',' '\n' | sed 's/^ *//; s/:.*//' | grep -v '^$' | sort -u
