#!/usr/bin/env bash
# The soaks of docs/RELIABILITY.md#soak: one long session (ctest runs shorter ones).
#   scripts/soak.sh [--frames 6000] [--volume marschner-lobb:48]           # a control session
#   scripts/soak.sh --viewer [--frames 3000] [--volume marschner-lobb:48]  # a viewer session,
#       browsers coming and going (Debian's chromium, chromium-driver, python3-selenium)
here=$(dirname "$0")
if [ "${1:-}" = --viewer ]; then
    shift
    exec /usr/bin/python3 "$here/soak_viewer.py" "$@"
fi
exec /usr/bin/python3 "$here/soak.py" "$@"
