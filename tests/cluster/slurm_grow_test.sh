#!/usr/bin/env bash
# Growing a campaign on a real single-node Slurm (issue 14: extend and run --until-decided "in
# batches the executors can schedule"), against the local executor's files:
#  1. `run` of 4 runs, then `extend --runs 8 --backend slurm`: one further array of exactly runs
#     4-7, the first 4 files untouched, all 8 byte-identical to the local executor's;
#  2. `run --until-decided --looks 3 --max-runs 16 --backend slurm`: looks at 4 and 8 runs, each
#     batch its own array, decided at 8 runs, files identical to local;
#  3. the same interrupted in its second batch (the array task running run 5 cancelled with
#     scancel while it runs): it stops before look 2 with exit 3; `resume` submits exactly run 5,
#     as attempt 2, and ends with exit 0; `run --until-decided` again continues the journaled plan
#     (no new plan, no new run) and decides at 8 runs.
#   slurm_grow_test.sh ROTORSWEEP
set -euo pipefail
source "$(dirname "$0")/test_lib.sh"

need_root "the Slurm growth test"
need_programs slurm-wlm slurmctld slurmd sbatch squeue scancel scontrol sinfo
need_programs munge munged
[ $# -eq 1 ] && [ -x "$1" ] || fail "usage: slurm_grow_test.sh ROTORSWEEP (the built executable)"
RS=$1
GROW="$SOURCE_DIR/tests/cluster/grow_campaign.json"
UNTIL=(--until-decided --looks 3 --max-runs 16)

work=$(mktemp -d /tmp/rs-slurm-grow.XXXXXX)
supervisor_pid=""
cleanup() {
  local rc=$?
  [ -z "$supervisor_pid" ] || kill "$supervisor_pid" 2>/dev/null || true
  "$SOURCE_DIR/scripts/cluster/slurm-down" "$work/slurm" || true
  if [ $rc -eq 0 ]; then rm -rf "$work"; else echo "kept for inspection: $work" >&2; fi
}
trap cleanup EXIT
start=$SECONDS

log "starting a private Slurm in $work/slurm"
"$SOURCE_DIR/scripts/cluster/slurm-up" "$work/slurm" >/dev/null
source "$work/slurm/env.sh"

log "local reference: run --until-decided (decides at 8 runs)"
"$RS" run "$GROW" --out "$work/local" "${UNTIL[@]}" --progress plain >"$work/local.out" 2>&1 ||
  { cat "$work/local.out"; fail "local --until-decided failed"; }
grep -q "decided    every requirement after 2 looks, 8 runs" "$work/local.out" ||
  { cat "$work/local.out"; fail "local --until-decided did not decide at 8 runs"; }
[ "$(count_files "$work/local")" -eq 8 ] || fail "local: $(count_files "$work/local") files, expected 8"

log "1. run 4 runs on Slurm, then extend --runs 8 --backend slurm"
"$RS" run "$GROW" --out "$work/ext" --backend slurm --runs-per-task 2 --progress plain >"$work/ext-run.out" 2>&1 ||
  { cat "$work/ext-run.out"; fail "slurm run of 4 runs failed"; }
stamps "$work/ext" 0 3 >"$work/ext-before.txt"
rc=0
"$RS" extend "$work/ext" --runs 8 --backend slurm --runs-per-task 2 --progress plain >"$work/ext.out" 2>&1 || rc=$?
cat "$work/ext.out"
[ $rc -eq 0 ] || fail "extend on slurm: exit $rc"
grep -q "generation 1 (4 → 8 runs" "$work/ext.out" || fail "extend did not report generation 1 (4 → 8 runs)"
[ "$(grep -c '"kind":"array"' "$work/ext/slurm/jobs.jsonl")" -eq 2 ] || fail "expected 2 arrays (run, extend)"
last=$(ls "$work"/ext/slurm/array-*.runs | tail -1)
[ "$(tr '\n' ' ' <"$last")" = "4:1 5:1 6:1 7:1 " ] || fail "extend's array $last: $(cat "$last"), expected runs 4-7"
stamps "$work/ext" 0 3 | cmp -s - "$work/ext-before.txt" || fail "extend rewrote runs 0-3"
[ "$(count_files "$work/ext")" -eq 8 ] || fail "after extend: $(count_files "$work/ext") files, expected 8"
same_run_files "$work/local" "$work/ext" 0 7
"$RS" status "$work/ext" >"$work/ext-status.txt"
grep -q "pending    0" "$work/ext-status.txt" || { cat "$work/ext-status.txt"; fail "status after extend: runs pending"; }
log "extend on slurm: runs 4-7 in one array, files identical to local"

log "2. run --until-decided --backend slurm"
rc=0
"$RS" run "$GROW" --out "$work/ud" --backend slurm --runs-per-task 2 "${UNTIL[@]}" --progress plain \
  >"$work/ud.out" 2>&1 || rc=$?
cat "$work/ud.out"
[ $rc -eq 0 ] || fail "until-decided on slurm: exit $rc"
grep -q "look       1/3 at 4 runs: low_tilt open, no_tilt open" "$work/ud.out" || fail "no open first look"
grep -q "look       2/3 at 8 runs: low_tilt PASS, no_tilt FAIL" "$work/ud.out" || fail "no decided second look"
[ "$(grep -c '"kind":"array"' "$work/ud/slurm/jobs.jsonl")" -eq 2 ] || fail "expected one array per batch (2)"
[ "$(count_files "$work/ud")" -eq 8 ] || fail "until-decided: $(count_files "$work/ud") files, expected 8"
same_run_files "$work/local" "$work/ud" 0 7
log "until-decided on slurm: two batches, decided at 8, files identical to local"

log "3. until-decided interrupted in its second batch (scancel of the task running run 5), resume"
rc=0
ROTORSWEEP_FAULT_INJECT="hang_first:5" "$RS" run "$GROW" --out "$work/ui" --backend slurm --runs-per-task 2 \
  --slurm-max-running 1 "${UNTIL[@]}" --progress plain >"$work/ui.out" 2>&1 &
supervisor_pid=$!
task=$(began_task "$work/ui" 5 1)
scancel "$task"
wait "$supervisor_pid" || rc=$?
supervisor_pid=""
cat "$work/ui.out"
[ $rc -eq 3 ] || fail "interrupted until-decided: exit $rc, expected 3 (run 5 missing)"
grep -q "sequential stopped before look 2" "$work/ui.out" || fail "did not stop before look 2"
[ ! -f "$work/ui/runs/000005.h5" ] || fail "run 5 has a file although its task was cancelled"
rc=0
ROTORSWEEP_FAULT_INJECT="hang_first:5" "$RS" resume "$work/ui" --progress plain >"$work/ui-resume.out" 2>&1 || rc=$?
cat "$work/ui-resume.out"
[ $rc -eq 0 ] || fail "resume after the interruption: exit $rc, expected 0"
last=$(ls "$work"/ui/slurm/array-*.runs | tail -1)
[ "$(tr '\n' ' ' <"$last")" = "5:2 " ] || fail "resume's array $last: $(cat "$last"), expected run 5 attempt 2"
has_event "$work/ui" finished 5 2 || fail "run 5 attempt 2: no finished event"
rc=0
"$RS" run "$GROW" --out "$work/ui" --backend slurm "${UNTIL[@]}" --progress plain >"$work/ui-again.out" 2>&1 || rc=$?
cat "$work/ui-again.out"
[ $rc -eq 0 ] || fail "until-decided again: exit $rc"
grep -q "continuing the plan in the journal" "$work/ui-again.out" || fail "the journaled plan was not continued"
grep -q "look       2/3 at 8 runs: low_tilt PASS, no_tilt FAIL" "$work/ui-again.out" || fail "no decided look 2"
[ "$(grep -c '"event":"sequential_plan"' "$work/ui/journal.jsonl")" -eq 1 ] || fail "a second sequential plan"
[ "$(grep -c '"kind":"array"' "$work/ui/slurm/jobs.jsonl")" -eq 3 ] || fail "expected 3 arrays (2 batches, resume)"
[ "$(count_files "$work/ui")" -eq 8 ] || fail "after resume: $(count_files "$work/ui") files, expected 8"
same_run_files "$work/local" "$work/ui" 0 7
log "interrupted until-decided: resume did run 5 (attempt 2), the plan continued, files identical"
echo "PASS in $((SECONDS - start)) s"
