#!/usr/bin/env bash
# Contact sheet of rendered frames:
#   tools/contact-sheet.sh PATTERN OUT.png FRAME[:LABEL] [FRAME[:LABEL] ...]
# PATTERN is the `mimic render --out` pattern (its '#' run is the zero-padded frame number).
# Each tile is the middle of its frame (CROP, default 60% of the width: a face framed in 16:9
# leaves the sides empty), labelled with the frame and its label. Needs ImageMagick.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 PATTERN OUT.png FRAME [FRAME ...]" >&2
  exit 2
fi
pattern=$1
out=$2
shift 2
hashes=$(printf '%s' "$pattern" | grep -o '#\+' | head -n1 || true)
if [ -z "$hashes" ]; then
  echo "$0: pattern '$pattern' has no '#' run for the frame number" >&2
  exit 2
fi
prefix=${pattern%%#*}
rest=${pattern#"$prefix"}
suffix=${rest#"$hashes"}
command -v montage >/dev/null || { echo "$0: montage (ImageMagick) is not installed" >&2; exit 1; }
mkdir -p "$(dirname "$out")"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
files=()
for arg in "$@"; do
  f=${arg%%:*}
  label="frame $f"
  [ "$arg" != "$f" ] && label="$label: ${arg#*:}"
  [[ "$f" =~ ^-?[0-9]+$ ]] || { echo "$0: '$arg' is not FRAME[:LABEL]" >&2; exit 2; }
  num=$(printf "%0${#hashes}d" "$f")
  file="${prefix}${num}${suffix}"
  [ -f "$file" ] || { echo "$0: $file: no such frame (render it first)" >&2; exit 1; }
  convert "$file" -gravity center -crop "${CROP:-60}%x100%+0+0" +repage "$work/$f.png"
  files+=(-label "$label" "$work/$f.png")
done
tmp="$(dirname "$out")/.$(basename "$out").tmp.png"
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf  # fonts-dejavu-core
fontArgs=()
[ -f "$font" ] && fontArgs=(-font "$font")
montage "${files[@]}" "${fontArgs[@]}" -tile 4x -geometry '+4+4' -resize 400x -background '#202020' -fill '#dddddd' \
  -pointsize 16 "$tmp"
mv -f "$tmp" "$out"
echo "$out: $# frames"
