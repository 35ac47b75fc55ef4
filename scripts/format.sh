#!/usr/bin/env bash
# Formats every C++ file with the root .clang-format, or with --check lists the files that
# differ and fails (ctest runs the check: label `format`).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-}
bad=0
checked=0
while IFS= read -r f; do
    checked=$((checked + 1))
    if [ "$mode" = "--check" ]; then
        if ! clang-format "$f" | cmp -s - "$f"; then
            echo "format.sh: $f differs from .clang-format (run scripts/format.sh)"
            bad=1
        fi
    else
        clang-format -i "$f"
    fi
done < <(git ls-files '*.h' '*.cpp' 2>/dev/null || find src compositor node host tests -name '*.h' -o -name '*.cpp')
# No file listed (a checkout without its index) would pass without checking anything.
[ "$checked" -gt 0 ] || { echo "format.sh: no C++ file found to check" >&2; exit 1; }
exit $bad
