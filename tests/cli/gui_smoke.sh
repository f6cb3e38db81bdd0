#!/bin/sh
# gui_smoke.sh ACCRETE MODEL: opens the GUI on MODEL under a private Xvfb for 120 frames.
command -v xvfb-run >/dev/null 2>&1 || { echo "skipped: xvfb-run is not installed"; exit 77; }
exec xvfb-run -a -s "-screen 0 1280x800x24" "$1" gui "$2" --frames 120
