#!/usr/bin/env bash
# Accounting after resume and requeue on a real single-node Slurm (issue 18, item 1): attempts are
# numbered across resumes, each fragment line is consumed once, and the run file decides "done".
# 8 runs of the cluster test campaign per scenario:
#  A. cancel + resume: the task running run 1 (which hangs on its first execution) is cancelled
#     with scancel; `resume` flies runs 1-3 as attempt 2 and ends with exit 0 and nothing missing
#     (before: the old fragment's "cancelled" for (1, 1) was taken for the new attempt 1, the real
#     result ignored, "1 run missing", exit 3);
#  B. crash + resume: run 2 crashes on both attempts; `resume` (no fault) submits one array of
#     exactly 2:3, journals each old crash once and retries nothing (before: the old crashes were
#     journaled again and a retry array followed);
#  C. `scontrol requeue` of the one array task while run 3 (hanging on its first execution) runs:
#     the second execution skips runs 0-2, whose files are complete (not rewritten), flies 3-7; the
#     first execution's "cancelled" does not end run 3's attempt; every run is journaled started
#     once and finished once, exit 0 (before: run 3 missing, exit 3, runs 0-2 flown again).
#   slurm_accounting_test.sh ROTORSWEEP [SCENARIO...]   (default: A B C)
set -euo pipefail
source "$(dirname "$0")/test_lib.sh"

need_root "the Slurm accounting test"
need_programs slurm-wlm slurmctld slurmd sbatch squeue scancel scontrol sinfo
need_programs munge munged
[ $# -ge 1 ] && [ -x "$1" ] || fail "usage: slurm_accounting_test.sh ROTORSWEEP [SCENARIO...] (the built executable)"
RS=$1
shift
SCENARIOS=${*:-A B C}
want() { [[ " $SCENARIOS " == *" $1 "* ]]; }
EIGHT=(--set /sampling/runs=8)

work=$(mktemp -d /tmp/rs-slurm-acct.XXXXXX)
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

log "local reference (8 runs)"
"$RS" run "$CAMPAIGN" "${EIGHT[@]}" --out "$work/local" --progress plain >"$work/local.out" 2>&1 ||
  { cat "$work/local.out"; fail "local run failed"; }

# The journal after the last campaign_started: session_events DIR.
session_events() { awk '/"event":"campaign_started"/ {buf=""} {buf = buf $0 "\n"} END {printf "%s", buf}' "$1/journal.jsonl"; }

if want A; then
log "A. cancel the task running run 1, then resume"
rc=0
ROTORSWEEP_FAULT_INJECT="hang_first:1" "$RS" run "$CAMPAIGN" "${EIGHT[@]}" --out "$work/a" --backend slurm \
  --runs-per-task 4 --slurm-max-running 1 --progress plain >"$work/a.out" 2>&1 &
supervisor_pid=$!
task=$(began_task "$work/a" 1 1)
scancel "$task"
wait "$supervisor_pid" || rc=$?
supervisor_pid=""
cat "$work/a.out"
[ $rc -eq 3 ] || fail "A: cancelled run: exit $rc, expected 3"
[ "$(count_files "$work/a")" -eq 5 ] || fail "A: $(count_files "$work/a") files after the cancel, expected 5 (0, 4-7)"
rc=0
"$RS" resume "$work/a" --progress plain >"$work/a-resume.out" 2>&1 || rc=$?
cat "$work/a-resume.out"
[ $rc -eq 0 ] || fail "A: resume after a cancel: exit $rc, expected 0 (a real result ignored?)"
last=$(ls "$work"/a/slurm/array-*.runs | tail -1)
[ "$(tr '\n' ' ' <"$last")" = "1:2 2:2 3:2 " ] || fail "A: resume's array $last: $(cat "$last"), expected 1:2 2:2 3:2"
session_events "$work/a" | grep -q '"event":"campaign_stopped".*"missing":0' || fail "A: the resume's session has runs missing"
for id in 1 2 3; do has_event "$work/a" finished "$id" 2 || fail "A: run $id attempt 2 not finished"; done
"$RS" status "$work/a" >"$work/a-status.txt"
grep -q "pending    0" "$work/a-status.txt" || { cat "$work/a-status.txt"; fail "A: status shows runs pending"; }
same_run_files "$work/local" "$work/a" 0 7
[ "$(count_files "$work/a")" -eq 8 ] || fail "A: $(count_files "$work/a") files after resume"

fi

if want B; then
log "B. run 2 crashes on both attempts, then resume without the fault"
rc=0
ROTORSWEEP_FAULT_INJECT="crash:2" "$RS" run "$CAMPAIGN" "${EIGHT[@]}" --out "$work/b" --backend slurm \
  --runs-per-task 4 --progress plain >"$work/b.out" 2>&1 || rc=$?
cat "$work/b.out"
[ $rc -eq 3 ] || fail "B: crashing run: exit $rc, expected 3"
has_event "$work/b" failed 2 1 && has_event "$work/b" failed 2 2 || fail "B: run 2's two crashes not journaled"
arrays_before=$(grep -c '"kind":"array"' "$work/b/slurm/jobs.jsonl")
rc=0
"$RS" resume "$work/b" --progress plain >"$work/b-resume.out" 2>&1 || rc=$?
cat "$work/b-resume.out"
[ $rc -eq 0 ] || fail "B: resume: exit $rc, expected 0"
[ "$(grep -c '"kind":"array"' "$work/b/slurm/jobs.jsonl")" -eq $((arrays_before + 1)) ] ||
  fail "B: resume submitted more than one array (a needless retry)"
last=$(ls "$work"/b/slurm/array-*.runs | tail -1)
[ "$(tr '\n' ' ' <"$last")" = "2:3 " ] || fail "B: resume's array $last: $(cat "$last"), expected 2:3"
[ "$(count_events "$work/b" failed 2)" -eq 2 ] || fail "B: run 2's crashes journaled $(count_events "$work/b" failed 2) times, expected 2"
session_events "$work/b" | grep -q '"event":"retried"' && fail "B: the resume retried something"
has_event "$work/b" finished 2 3 || fail "B: run 2 attempt 3 not finished"
same_run_files "$work/local" "$work/b" 0 7
[ "$(count_files "$work/b")" -eq 8 ] || fail "B: $(count_files "$work/b") files after resume"

fi

if want C; then
log "C. scontrol requeue of the array task while run 3 runs"
rc=0
ROTORSWEEP_FAULT_INJECT="hang_first:3" "$RS" run "$CAMPAIGN" "${EIGHT[@]}" --out "$work/c" --backend slurm \
  --runs-per-task 8 --progress plain >"$work/c.out" 2>&1 &
supervisor_pid=$!
task=$(began_task "$work/c" 3 1)
stamps "$work/c" 0 2 >"$work/c-before.txt"
scontrol requeue "$task"
# A requeued job waits (BeginTime = now + the credential lifetime, 120 s) before it may start
# again. Once it is pending, and its first execution's credential has been revoked (started
# sooner, slurmctld kills it: "Job credential revoked"), let it start now.
for _ in $(seq 300); do
  [ "$(squeue -h -j "$task" -o %T 2>/dev/null)" = PENDING ] && break
  sleep 0.1
done
sleep 2
scontrol update JobId="$task" StartTime=now
wait "$supervisor_pid" || rc=$?
supervisor_pid=""
cat "$work/c.out"
[ "$(ls "$work"/c/slurm/journal/*.jsonl | wc -l)" -eq 2 ] || fail "C: expected 2 fragments (two executions of the task)"
[ $rc -eq 0 ] || fail "C: requeued task: exit $rc, expected 0"
stamps "$work/c" 0 2 | cmp -s - "$work/c-before.txt" || fail "C: the requeued task rewrote runs 0-2"
second=$(ls -t "$work"/c/slurm/journal/*.jsonl | head -1)
for id in 0 1 2; do
  grep -F '"event":"began"' "$second" | grep -qE "\"run\":$id[,}]" && fail "C: the second execution flew run $id again"
  grep -F '"skipped":1' "$second" | grep -qE "\"run\":$id[,}]" || fail "C: the second execution did not skip run $id"
done
for id in $(seq 0 7); do
  [ "$(count_events "$work/c" started "$id")" -eq 1 ] || fail "C: run $id started $(count_events "$work/c" started "$id") times in the journal"
  [ "$(count_events "$work/c" finished "$id")" -eq 1 ] || fail "C: run $id finished $(count_events "$work/c" finished "$id") times in the journal"
done
grep -q '"event":"failed"' "$work/c/journal.jsonl" && fail "C: a failed event after the requeue"
same_run_files "$work/local" "$work/c" 0 7
[ "$(count_files "$work/c")" -eq 8 ] || fail "C: $(count_files "$work/c") files"
fi
log "accounting after cancel, crash and requeue: each attempt journaled once, the files decide"
echo "PASS in $((SECONDS - start)) s"
