#!/usr/bin/env bash
# rov_sim campaign as a user runs it: a small campaign whole, one run replayed alone, the same
# campaign in two shards merged; bad input gives one line and exit 2.
# usage: test_campaign.sh ROV_SIM SOURCE_DIR [--with-plot]
set -u
sim=$1
src=$2
with_plot=${3:-}
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; fi; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
plot=--no-plot
[ "$with_plot" = --with-plot ] && plot=""

# 3 runs x 2 variants of 30 s of the station keeping in a current.
cat >"$tmp/c.toml" <<TOML
[campaign]
name = "t"
scenario = "$src/sim_host/scenarios/station_keeping_current.toml"
runs = 3
seed = 7
duration_s = 30.0
split_s = 10.0
[draw]
current_speed_m_s = [0.2, 0.4]
current_direction_deg = [0.0, 360.0]
plant_mass_scale = {mean = 1.0, std = 0.05}
[[variant]]
name = "paper"
[[variant]]
name = "e_mod"
e_mod_nu = 0.05
TOML

# shellcheck disable=SC2086
"$sim" campaign "$tmp/c.toml" --out "$tmp/all" $plot >"$tmp/all.out" 2>"$tmp/all.err"
check "[ $? -eq 0 ]" "whole campaign failed: $(tail -3 "$tmp/all.err")"
check "[ \$(tail -n +2 '$tmp/all/runs.csv' | wc -l) -eq 6 ]" "runs.csv has not 3 x 2 rows"
check "[ \$(tail -n +2 '$tmp/all/summary.csv' | wc -l) -eq 2 ]" "summary.csv has not one row per variant"
check "grep -q '^paper  *3/3' '$tmp/all.out'" "the table does not list paper with 3/3 runs: $(cat "$tmp/all.out")"
check "grep -q 'runs done' '$tmp/all.err'" "no progress on stderr"
check "[ -s '$tmp/all/theta/run-2-e_mod.csv' ]" "no estimate series for run 2, e_mod"
check "[ \$(tail -n +2 '$tmp/all/theta/run-0-paper.csv' | wc -l) -eq 30 ]" "the estimate series is not at 1 Hz"
[ -z "$plot" ] && check "[ -s '$tmp/all/campaign.png' ]" "no campaign.png"
# The runs differ (each its own sea), the variants of one run share it.
check "[ \$(cut -d, -f3 '$tmp/all/runs.csv' | tail -n +2 | sort -u | wc -l) -eq 3 ]" "3 runs, not 3 seeds"
check "[ \$(awk -F, 'NR > 1 && \$1 == 1 {print \$4}' '$tmp/all/runs.csv' | sort -u | wc -l) -eq 1 ]" \
  "the variants of run 1 met different currents"

# --run 1 alone: the same rows, byte for byte.
"$sim" campaign "$tmp/c.toml" --out "$tmp/one" --run 1 --no-plot >/dev/null 2>"$tmp/one.err"
check "[ $? -eq 0 ]" "--run 1 failed: $(tail -2 "$tmp/one.err")"
check "diff <(grep '^1,' '$tmp/all/runs.csv') <(tail -n +2 '$tmp/one/runs.run-1.csv') >/dev/null" \
  "--run 1 does not replay run 1 exactly"
check "cmp -s '$tmp/all/theta/run-1-paper.csv' '$tmp/one/theta/run-1-paper.csv'" "--run 1: other estimates"

# Two shards into one directory, then --merge: the same summary as the whole campaign.
for k in 0 1; do
  "$sim" campaign "$tmp/c.toml" --out "$tmp/sh" --shard $k/2 --no-plot >/dev/null 2>"$tmp/sh.err"
  check "[ $? -eq 0 ]" "--shard $k/2 failed: $(tail -2 "$tmp/sh.err")"
done
check "[ -s '$tmp/sh/runs.shard-0-of-2.csv' ] && [ -s '$tmp/sh/runs.shard-1-of-2.csv' ]" "shard files missing"
"$sim" campaign "$tmp/c.toml" --out "$tmp/sh" --merge --no-plot >"$tmp/merge.out" 2>"$tmp/merge.err"
check "[ $? -eq 0 ]" "--merge failed: $(cat "$tmp/merge.err")"
check "cmp -s '$tmp/all/summary.csv' '$tmp/sh/summary.csv'" "the merged shards' summary differs from the whole run's"
# A shard missing: --merge says which, exit 1.
rm "$tmp/sh/runs.shard-1-of-2.csv"
"$sim" campaign "$tmp/c.toml" --out "$tmp/sh" --merge --no-plot >/dev/null 2>"$tmp/merge.err"
check "[ $? -eq 1 ] && grep -q 'missing (first: 1/paper)' '$tmp/merge.err'" "merge with a shard missing: $(cat "$tmp/merge.err")"

# Bad input: exit 2, one line on stderr.
sed 's/^runs = 3/runs = 3\nspeed = 1/' "$tmp/c.toml" >"$tmp/bad1.toml"
sed 's/^current_speed_m_s = .*/current_speed_m_s = [0.4, 0.2]/' "$tmp/c.toml" >"$tmp/bad2.toml"
sed 's/^name = "e_mod"/name = "paper"/' "$tmp/c.toml" >"$tmp/bad3.toml"
for args in "$tmp/bad1.toml --out $tmp/x" "$tmp/bad2.toml --out $tmp/x" "$tmp/bad3.toml --out $tmp/x" \
            "$tmp/c.toml --out $tmp/x --shard 2/2" "$tmp/c.toml --out $tmp/x --run 3" "$tmp/c.toml" \
            "$tmp/c.toml --out $tmp/x --run 0 --shard 0/2" "--out $tmp/x" "$tmp/c.toml --out $tmp/x --jobs 0"; do
  # shellcheck disable=SC2086
  "$sim" campaign $args >"$tmp/out" 2>"$tmp/err"
  rc=$?
  check "[ $rc -eq 2 ]" "'campaign $args' exit $rc, expected 2"
  check "[ \$(wc -l <'$tmp/err') -eq 1 ]" "'campaign $args' stderr is not one line: $(cat "$tmp/err")"
done
check "grep -q \"'paper' twice\" <(\"$sim\" campaign '$tmp/bad3.toml' --out '$tmp/x' 2>&1)" "a repeated variant name"
"$sim" campaign --help >"$tmp/out" 2>&1
check "[ $? -eq 0 ] && grep -q '^usage: rov_sim campaign' '$tmp/out'" "campaign --help"

# The shipped CI case (README): every run of every variant completes, one summary row each.
"$sim" campaign "$src/sim_host/campaigns/sea_small.toml" --out "$tmp/sea" --no-plot >"$tmp/sea.out" 2>"$tmp/sea.err"
check "[ $? -eq 0 ]" "sea_small.toml failed: $(tail -2 "$tmp/sea.err")"
check "[ \$(awk -F, 'NR > 1 && \$9 == 1' '$tmp/sea/runs.csv' | wc -l) -eq 24 ]" "sea_small: not 24 completed runs"
check "[ \$(tail -n +2 '$tmp/sea/summary.csv' | wc -l) -eq 6 ]" "sea_small: not 6 summary rows"

# The winner on the same seas (README "In a current"; tests/sitl/compare_laws.py prints every
# ratio). Station keeping, 4 x 2 min: the firmware's law holds station where the paper's drifts
# metres downstream (measured 507 x in x, 644 x in y, 247 x in yaw), and stays within 3 x of the
# PID baseline (measured pid / firmware: x 0.82, y 2.24, yaw 0.69, at 2-5 mm). Lawn-mower, 4 x
# 200 s (the first pattern, estimates still learning): the firmware's law tracks x 1.24 x, y
# 1.07 x and yaw 1.66 x tighter than the PID, which holds pitch 1.3 x tighter in these first
# minutes (the one-hour tables: x 1.5 x, y 1.9 x, yaw 1.7 x for the firmware's law, pitch even).
# The bounds below are the measured ratios with margin.
laws="$src/tests/sitl/compare_laws.py"
check "python3 '$laws' '$tmp/sea/summary.csv' firmware paper x:50 y:50 yaw:20" "sea_small: firmware against paper"
check "python3 '$laws' '$tmp/sea/summary.csv' firmware pid x:0.333 y:0.333 yaw:0.333" "sea_small: firmware within 3 x of pid"
"$sim" campaign "$src/sim_host/campaigns/lawnmower_small.toml" --out "$tmp/lm" --no-plot >"$tmp/lm.out" 2>"$tmp/lm.err"
check "[ $? -eq 0 ]" "lawnmower_small.toml failed: $(tail -2 "$tmp/lm.err")"
check "python3 '$laws' '$tmp/lm/summary.csv' firmware pid x:1.1 y:0.9 pitch:0.6 yaw:1.3" "lawnmower_small: firmware against pid"

[ $fail -eq 0 ] && echo "campaign CLI: all checks passed"
exit $fail
