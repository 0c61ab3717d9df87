#!/bin/sh
# check_png.sh FILE WIDTH HEIGHT COMMAND [ARGS...]
# Removes FILE, runs COMMAND (which must write FILE), and passes when it exits 0 and FILE is a PNG
# (its 8-byte signature, then an IHDR chunk) of WIDTH x HEIGHT pixels (IHDR's big-endian fields).
file=$1
width=$2
height=$3
shift 3
rm -f "$file"
"$@" || { echo "check_png: the command failed" >&2; exit 1; }
[ -f "$file" ] || { echo "check_png: $file was not written" >&2; exit 1; }
bytes=$(od -An -tx1 -N24 "$file" | tr -d ' \n')
signature=$(printf '%s' "$bytes" | cut -c1-16)
chunk=$(printf '%s' "$bytes" | cut -c25-32)
if [ "$signature" != "89504e470d0a1a0a" ] || [ "$chunk" != "49484452" ]; then
  echo "check_png: $file is not a PNG (first bytes $bytes)" >&2
  exit 1
fi
got_width=$(printf '%d' "0x$(printf '%s' "$bytes" | cut -c33-40)")
got_height=$(printf '%d' "0x$(printf '%s' "$bytes" | cut -c41-48)")
if [ "$got_width" != "$width" ] || [ "$got_height" != "$height" ]; then
  echo "check_png: $file is ${got_width}x${got_height}, expected ${width}x${height}" >&2
  exit 1
fi
ls "$file".tmp.* >/dev/null 2>&1 && { echo "check_png: a temporary file was left" >&2; exit 1; }
rm -f "$file"
echo "check_png: $file is a ${width}x${height} PNG"
