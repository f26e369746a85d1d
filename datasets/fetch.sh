#!/usr/bin/env bash
# Fetches the data Noctua's default run and tests need on a machine without
# ../shared/datasets: Debian's opencv-doc package ships the Middlebury 2006 Aloe
# pair at full size with ground truth, and 13 chessboard stereo pairs (9x6 inner
# corners). `apt-get download` needs no root. Files are checked against
# datasets/opencv-doc.sha256 and land in datasets/cache/opencv-doc/ (git-ignored).
# Idempotent: exits at once when the cache is complete and verified.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cache="$here/cache/opencv-doc"
sums="$here/opencv-doc.sha256"

verify() { (cd "$cache" && sha256sum --quiet -c "$sums") >/dev/null 2>&1; }

if [ -d "$cache" ] && verify; then
  echo "fetch: datasets/cache/opencv-doc is complete ($(wc -l < "$sums") files verified)"
  exit 0
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "fetch: downloading Debian package opencv-doc (about 95 MB)"
if ! (cd "$tmp" && apt-get download opencv-doc >/dev/null 2>"$tmp/err"); then
  echo "fetch: apt-get download opencv-doc failed: $(tail -1 "$tmp/err") (run 'apt-get update' first?)" >&2
  exit 1
fi
dpkg-deb -x "$tmp"/opencv-doc_*.deb "$tmp/x"
src="$tmp/x/usr/share/doc/opencv-doc/examples/data"
mkdir -p "$cache.partial"
while read -r _ name; do
  [ -f "$src/$name" ] || { echo "fetch: $name is missing from opencv-doc" >&2; exit 1; }
  cp "$src/$name" "$cache.partial/$name"
done < "$sums"
if ! (cd "$cache.partial" && sha256sum --quiet -c "$sums"); then
  echo "fetch: checksum mismatch in opencv-doc files (see above); cache left untouched" >&2
  exit 1
fi
rm -rf "$cache"
mv "$cache.partial" "$cache"
echo "fetch: datasets/cache/opencv-doc ready ($(wc -l < "$sums") files)"
