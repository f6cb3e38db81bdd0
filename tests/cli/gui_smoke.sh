#!/bin/sh
# gui_smoke.sh ACCRETE MODEL: opens the GUI on MODEL under a private Xvfb, waits for the plan,
# saves the window with its panels and checks that a picture of the window's size came out.
command -v xvfb-run >/dev/null 2>&1 || { echo "skipped: xvfb-run is not installed"; exit 77; }
out=$(mktemp -d) || exit 1
trap 'rm -rf "$out"' EXIT
xvfb-run -a -s "-screen 0 1280x800x24" "$1" gui "$2" --view field --frames 2000 \
  --screenshot "$out/window.png" || exit 1
[ -s "$out/window.png" ] || { echo "no screenshot was written"; exit 1; }
# PNG header: width and height are big-endian at bytes 16..23.
size=$(od -An -tu1 -j16 -N8 "$out/window.png" | tr -s ' ' | sed 's/^ //')
[ "$size" = "0 0 5 0 0 0 3 32" ] || { echo "unexpected screenshot size: $size"; exit 1; }
echo "window screenshot: 1280x800"
