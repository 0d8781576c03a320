#!/usr/bin/env bash
# optimize and worst-case on the cluster backends (issue 17): the synthetic problem
# (tests/optimize/synthetic_campaign.json) with a small budget, flown locally, then under
# `mpirun -n 3 ... --backend mpi` and on a private single-node Slurm started here
# (scripts/cluster/slurm-up, `--backend slurm`): each backend must give the same evaluations
# (designs and objectives), the same optimum and the same verification objective bit for bit as
# local (every run is determined by its campaign and run id), and the worst case the same inputs
# and value. As a non-root user it skips loudly (exit 77), as the other cluster tests.
#   optimize_cluster_test.sh ROTORSWEEP [mpi|slurm]
set -euo pipefail
source "$(dirname "$0")/../cluster/test_lib.sh"

need_root "the optimize cluster test"
[ $# -eq 2 ] && [ -x "$1" ] || fail "usage: optimize_cluster_test.sh ROTORSWEEP mpi|slurm"
RS=$1
BACKEND=$2
SYNTHETIC="$SOURCE_DIR/tests/optimize/synthetic_campaign.json"
# Budgets small enough for a few submissions: 3 evaluations of 4 runs, 2 verification runs; the
# worst case: a 2 x 2 screening grid, 6 local evaluations (BOBYQA: its 5 initial points fly as one batch).
OPT_SETS=(--set /optimize/algorithm/max_evaluations=3 --set /optimize/verification/runs=2)
WC_SETS=(--set '/worst_case={"metric":"landing_distance","sense":"maximize","screening_levels":2,"local":{"max_evaluations":6}}')

work=$(mktemp -d /tmp/rs-optimize-cluster.XXXXXX)
cleanup() {
  local rc=$?
  [ "$BACKEND" != slurm ] || "$SOURCE_DIR/scripts/cluster/slurm-down" "$work/slurm" >/dev/null 2>&1 || true
  if [ $rc -eq 0 ]; then rm -rf "$work"; else echo "kept for inspection: $work" >&2; fi
}
trap cleanup EXIT
start=$SECONDS

# same_result A B: the same evaluations (x, objective), optimum and verification / worst case.
same_result() {
  python3 - "$1/result.json" "$2/result.json" <<'PY' || fail "$1 and $2 differ (above)"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def key(r):
    if r["kind"] == "optimize":
        return {"evaluations": [(e["x"], e["objective"]) for e in r["evaluations"]],
                "optimum": r["optimum"], "verification": r["verification"]["objective"]}
    return {"evaluations": [(e["x"], e["value"]) for e in r["evaluations"]],
            "inputs": r["inputs"], "value": r["value"], "replay": r["replay"]["value"]}
ka, kb = key(a), key(b)
if ka != kb:
    print("local:  ", ka, "\nbackend:", kb)
    sys.exit(1)
print("identical:", len(ka["evaluations"]), "evaluations")
PY
}

log "local reference: optimize and worst-case"
"$RS" optimize "$SYNTHETIC" --out "$work/local-opt" -w 2 -q "${OPT_SETS[@]}" >"$work/local-opt.out" 2>&1 ||
  { cat "$work/local-opt.out"; fail "local optimize failed"; }
"$RS" worst-case "$SYNTHETIC" --out "$work/local-wc" -w 2 -q "${WC_SETS[@]}" >"$work/local-wc.out" 2>&1 ||
  { cat "$work/local-wc.out"; fail "local worst-case failed"; }

case "$BACKEND" in
  mpi)
    need_programs openmpi-bin mpirun
    [ -x "$(dirname "$RS")/rotorsweep-mpi" ] || fail "$(dirname "$RS")/rotorsweep-mpi not built (libopenmpi-dev missing at configure time)"
    MPI=(mpirun -n 3 --oversubscribe --bind-to none --allow-run-as-root)
    log "mpirun -n 3: optimize --backend mpi"
    "${MPI[@]}" "$RS" optimize "$SYNTHETIC" --out "$work/b-opt" --backend mpi -q "${OPT_SETS[@]}" \
      >"$work/b-opt.out" 2>&1 || { cat "$work/b-opt.out"; fail "mpi optimize failed"; }
    log "mpirun -n 3: worst-case --backend mpi"
    "${MPI[@]}" "$RS" worst-case "$SYNTHETIC" --out "$work/b-wc" --backend mpi -q "${WC_SETS[@]}" \
      >"$work/b-wc.out" 2>&1 || { cat "$work/b-wc.out"; fail "mpi worst-case failed"; }
    grep -q '"backend":"mpi"' "$work/b-opt/evals/000000/journal.jsonl" || fail "evaluation 0 not flown on mpi"
    grep -q '"backend":"mpi"' "$work/b-wc/screening/journal.jsonl" || fail "screening not flown on mpi"
    ;;
  slurm)
    need_programs slurm-wlm slurmctld slurmd sbatch squeue scancel scontrol sinfo
    need_programs munge munged
    log "starting a private Slurm in $work/slurm"
    "$SOURCE_DIR/scripts/cluster/slurm-up" "$work/slurm" >/dev/null
    source "$work/slurm/env.sh"
    log "optimize --backend slurm"
    "$RS" optimize "$SYNTHETIC" --out "$work/b-opt" --backend slurm --runs-per-task 2 --slurm-time 10 -q \
      "${OPT_SETS[@]}" >"$work/b-opt.out" 2>&1 || { cat "$work/b-opt.out"; fail "slurm optimize failed"; }
    log "worst-case --backend slurm"
    "$RS" worst-case "$SYNTHETIC" --out "$work/b-wc" --backend slurm --runs-per-task 4 --slurm-time 10 -q \
      "${WC_SETS[@]}" >"$work/b-wc.out" 2>&1 || { cat "$work/b-wc.out"; fail "slurm worst-case failed"; }
    for d in "$work/b-opt/evals/000000" "$work/b-opt/verification" "$work/b-wc/screening" "$work/b-wc/worst"; do
      grep -q '"backend":"slurm"' "$d/journal.jsonl" || fail "$d not flown on slurm"
      grep -q '"kind":"array"' "$d/slurm/jobs.jsonl" || fail "$d: no array job submitted"
    done
    ;;
  *) fail "unknown backend $BACKEND" ;;
esac
cat "$work/b-opt.out" "$work/b-wc.out"
same_result "$work/local-opt" "$work/b-opt"
same_result "$work/local-wc" "$work/b-wc"
# The run files of an evaluation are those of the local one, byte for byte.
same_run_files "$work/local-opt/evals/000000" "$work/b-opt/evals/000000" 0 3
same_run_files "$work/local-wc/worst" "$work/b-wc/worst" 0 0
log "optimize and worst-case on $BACKEND: the same as local"
echo "PASS in $((SECONDS - start)) s"
