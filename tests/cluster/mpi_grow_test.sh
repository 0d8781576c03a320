#!/usr/bin/env bash
# Growing a campaign under a real mpirun (issue 14: extend and run --until-decided "in batches the
# executors can schedule"), against the local executor's files:
#  1. `mpirun -n 3 rotorsweep run` of 4 runs, then `mpirun -n 3 rotorsweep extend --runs 8
#     --backend mpi`: only runs 4-7 started, the first 4 files untouched, all 8 byte-identical to
#     the local executor's;
#  2. `mpirun -n 3 rotorsweep run --until-decided --looks 3 --max-runs 16 --backend mpi`: both
#     batches in one mpirun, decided at 8 runs, files identical to local;
#  3. the same interrupted in its second batch (two SIGINTs to rank 0 while run 5 hangs: the
#     supervisor's Ctrl-C): exit 130, run 5 missing; `mpirun ... resume --backend mpi` runs
#     exactly run 5, as attempt 2; `mpirun ... run --until-decided` again continues the journaled
#     plan and decides at 8 runs.
#   mpi_grow_test.sh ROTORSWEEP
set -euo pipefail
source "$(dirname "$0")/test_lib.sh"

need_root "the MPI growth test"
need_programs openmpi-bin mpirun
[ $# -eq 1 ] && [ -x "$1" ] || fail "usage: mpi_grow_test.sh ROTORSWEEP (the built executable)"
RS=$1
[ -x "$(dirname "$RS")/rotorsweep-mpi" ] ||
  fail "$(dirname "$RS")/rotorsweep-mpi not built: Open MPI's development files (libopenmpi-dev) were missing at configure time"
GROW="$SOURCE_DIR/tests/cluster/grow_campaign.json"
UNTIL=(--until-decided --looks 3 --max-runs 16)
MPIRUN=(mpirun -n 3 --oversubscribe --bind-to none --allow-run-as-root)

work=$(mktemp -d /tmp/rs-mpi-grow.XXXXXX)
mpirun_pid=""
cleanup() {
  local rc=$?
  [ -z "$mpirun_pid" ] || kill "$mpirun_pid" 2>/dev/null || true
  if [ $rc -eq 0 ]; then rm -rf "$work"; else echo "kept for inspection: $work" >&2; fi
}
trap cleanup EXIT
start=$SECONDS

log "local reference: run --until-decided (decides at 8 runs)"
"$RS" run "$GROW" --out "$work/local" "${UNTIL[@]}" --progress plain >"$work/local.out" 2>&1 ||
  { cat "$work/local.out"; fail "local --until-decided failed"; }
grep -q "decided    every requirement after 2 looks, 8 runs" "$work/local.out" ||
  { cat "$work/local.out"; fail "local --until-decided did not decide at 8 runs"; }

log "1. mpirun: run 4 runs, then extend --runs 8 --backend mpi"
"${MPIRUN[@]}" "$RS" run "$GROW" --out "$work/ext" --backend mpi --progress plain >"$work/ext-run.out" 2>&1 ||
  { cat "$work/ext-run.out"; fail "mpi run of 4 runs failed"; }
stamps "$work/ext" 0 3 >"$work/ext-before.txt"
rc=0
"${MPIRUN[@]}" "$RS" extend "$work/ext" --runs 8 --backend mpi --progress plain >"$work/ext.out" 2>&1 || rc=$?
cat "$work/ext.out"
[ $rc -eq 0 ] || fail "extend under mpirun: exit $rc"
grep -q "generation 1 (4 → 8 runs" "$work/ext.out" || fail "extend did not report generation 1 (4 → 8 runs)"
stamps "$work/ext" 0 3 | cmp -s - "$work/ext-before.txt" || fail "extend rewrote runs 0-3"
for id in 0 1 2 3; do
  [ "$(count_events "$work/ext" started "$id")" -eq 1 ] || fail "run $id started again by extend"
done
[ "$(grep '"event":"started"' "$work/ext/journal.jsonl" | grep -c 'rank [12]"')" -eq 8 ] ||
  fail "not every run was started by a serving rank"
[ "$(count_files "$work/ext")" -eq 8 ] || fail "after extend: $(count_files "$work/ext") files, expected 8"
same_run_files "$work/local" "$work/ext" 0 7
log "extend under mpirun: runs 4-7 only, files identical to local"

log "2. mpirun: run --until-decided --backend mpi"
rc=0
"${MPIRUN[@]}" "$RS" run "$GROW" --out "$work/ud" --backend mpi "${UNTIL[@]}" --progress plain \
  >"$work/ud.out" 2>&1 || rc=$?
cat "$work/ud.out"
[ $rc -eq 0 ] || fail "until-decided under mpirun: exit $rc"
grep -q "look       2/3 at 8 runs: low_tilt PASS, no_tilt FAIL" "$work/ud.out" || fail "no decided second look"
[ "$(grep -c '"event":"campaign_started"' "$work/ud/journal.jsonl")" -eq 2 ] || fail "expected 2 batches"
[ "$(count_files "$work/ud")" -eq 8 ] || fail "until-decided: $(count_files "$work/ud") files, expected 8"
same_run_files "$work/local" "$work/ud" 0 7
log "until-decided under mpirun: two batches in one mpirun, decided at 8, files identical"

log "3. until-decided interrupted in its second batch (Ctrl-C twice to rank 0 while run 5 hangs)"
rc=0
ROTORSWEEP_FAULT_INJECT="hang_first:5" "${MPIRUN[@]}" "$RS" run "$GROW" --out "$work/ui" --backend mpi \
  "${UNTIL[@]}" --progress plain >"$work/ui.out" 2>&1 &
mpirun_pid=$!
hung=""
for _ in $(seq 600); do
  hung=$(pgrep -f "rotorsweep worker $work/ui 5 --attempt 1" || true)
  [ -n "$hung" ] && break
  sleep 0.1
done
[ -n "$hung" ] || fail "the worker of run 5 never appeared"
rank0=""
for pid in $(pgrep -f "rotorsweep-mpi run $GROW --out $work/ui"); do
  tr '\0' '\n' <"/proc/$pid/environ" | grep -qx "OMPI_COMM_WORLD_RANK=0" && rank0=$pid
done
[ -n "$rank0" ] || fail "rank 0 of the interrupted mpirun not found"
kill -INT "$rank0"
sleep 1
kill -INT "$rank0"
wait "$mpirun_pid" || rc=$?
mpirun_pid=""
cat "$work/ui.out"
[ $rc -eq 130 ] || fail "interrupted until-decided under mpirun: exit $rc, expected 130"
[ ! -f "$work/ui/runs/000005.h5" ] || fail "run 5 has a file although it was killed"
grep -q '"reason":"interrupted"' "$work/ui/journal.jsonl" || fail "no campaign_stopped interrupted"
rc=0
ROTORSWEEP_FAULT_INJECT="hang_first:5" "${MPIRUN[@]}" "$RS" resume "$work/ui" --backend mpi --progress plain \
  >"$work/ui-resume.out" 2>&1 || rc=$?
cat "$work/ui-resume.out"
[ $rc -eq 0 ] || fail "resume under mpirun: exit $rc"
has_event "$work/ui" started 5 2 || fail "resume did not start run 5 as attempt 2"
rc=0
"${MPIRUN[@]}" "$RS" run "$GROW" --out "$work/ui" --backend mpi "${UNTIL[@]}" --progress plain \
  >"$work/ui-again.out" 2>&1 || rc=$?
cat "$work/ui-again.out"
[ $rc -eq 0 ] || fail "until-decided again under mpirun: exit $rc"
grep -q "continuing the plan in the journal" "$work/ui-again.out" || fail "the journaled plan was not continued"
grep -q "look       2/3 at 8 runs: low_tilt PASS, no_tilt FAIL" "$work/ui-again.out" || fail "no decided look 2"
[ "$(count_files "$work/ui")" -eq 8 ] || fail "after resume: $(count_files "$work/ui") files, expected 8"
same_run_files "$work/local" "$work/ui" 0 7
log "interrupted until-decided under mpirun: resume did run 5 (attempt 2), the plan continued"
echo "PASS in $((SECONDS - start)) s"
