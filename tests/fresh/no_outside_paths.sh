#!/usr/bin/env bash
# Fails when a tracked file names a path outside the repository (the absolute path of the
# developers' work tree, or a path up into the shared folder beside it) or cites a document
# by the name of one that is not in the repository: whoever clones the project gets only what
# it carries (the sourced facts sit beside the code that uses them, e.g. hal/dvl/PROTOCOL.md,
# hal/mavlink/README.md, tests/vcan/VM.md).
set -euo pipefail
cd "$(dirname "$0")/../.."
pattern='/wor[k]/|\.\./share[d]|(^|[^A-Za-z_.-])(protocols|operator-and-navigation|bluerov2_heavy|vcan-vm|missions-health-acoustic|adaptive-control-of-rovs)\.(md|txt)'
# The pattern is written so that this file does not match it: every tracked file is checked.
hits=$(git ls-files -z | xargs -0 grep -nIE "$pattern" -- 2>/dev/null || true)
if [[ -n $hits ]]; then
  printf '%s\n' "$hits"
  echo "no_outside_paths: $(printf '%s\n' "$hits" | wc -l) line(s) name a path or document outside the repository" >&2
  exit 1
fi
echo "no_outside_paths: $(git ls-files | wc -l) tracked files name nothing outside the repository"
