#!/usr/bin/env bash
# Prints the README's N-th ```sh block (1: install + main job, 2: the whole suite), exactly as
# README.md writes it, so CI runs what a newcomer runs and the two cannot drift apart.
#   tests/fresh/readme_command.sh N [README]
set -euo pipefail
n=${1:?usage: readme_command.sh N [README]}
readme=${2:-$(dirname "$0")/../../README.md}
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "readme_command: N must be a positive integer, got '$n'" >&2; exit 2; }
[[ -r $readme ]] || { echo "readme_command: cannot read $readme" >&2; exit 2; }
out=$(awk -v want="$n" '
  /^```sh[[:space:]]*$/ { k++; if (k == want) { f = 1; next } }
  /^```/ { if (f) exit; next }
  f { print }' "$readme")
[[ -n $out ]] || { echo "readme_command: README has no ${n}. sh block" >&2; exit 1; }
printf '%s\n' "$out"
