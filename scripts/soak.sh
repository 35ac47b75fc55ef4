#!/usr/bin/env bash
# The soak of docs/RELIABILITY.md#soak: one session of 2,000 frames (scripts/soak.py says how).
#   scripts/soak.sh [--frames 2000] [--volume marschner-lobb:48]
exec /usr/bin/python3 "$(dirname "$0")/soak.py" "$@"
