# Shared helpers of the cluster tests (sourced). The tests drive the real engines: a private
# single-node Slurm (scripts/cluster/slurm-up) and Open MPI's mpirun.
#   SKIP (exit 77, ctest SKIP_RETURN_CODE): not root — a private Slurm and mpirun as root need it.
#   FAIL with a message: a program the packages of scripts/install-deps provide is missing.

SOURCE_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
CAMPAIGN="$SOURCE_DIR/tests/cluster/tiny_campaign.json"

log() { echo "[$(date +%T)] $*"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

need_root() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "SKIPPED: $1 needs root (a private Slurm runs its daemons as root; mpirun as root is"
    echo "         what CI does). Run make test as root to run it."
    exit 77
  fi
}

need_programs() {  # need_programs PACKAGE PROGRAM...
  local package=$1 p
  shift
  for p in "$@"; do
    command -v "$p" >/dev/null 2>&1 ||
      fail "'$p' not found: the package '$package' is missing (scripts/install-deps installs it)"
  done
}

# The run files of two campaign directories, byte for byte: every run in `ids` must have a file
# in both or in neither, and present files must be identical.
same_run_files() {  # same_run_files DIR_A DIR_B FIRST LAST
  local a=$1 b=$2 id name
  for id in $(seq "$3" "$4"); do
    name=$(printf '%06d.h5' "$id")
    if [ -f "$a/runs/$name" ] && [ -f "$b/runs/$name" ]; then
      cmp -s "$a/runs/$name" "$b/runs/$name" || fail "runs/$name differs between $a and $b"
    elif [ -f "$a/runs/$name" ] || [ -f "$b/runs/$name" ]; then
      fail "runs/$name exists in only one of $a and $b"
    fi
  done
}

count_files() { find "$1/runs" -maxdepth 1 -name '*.h5' | wc -l; }

# Whether the journal holds an event for a run and attempt: has_event DIR EVENT RUN ATTEMPT.
has_event() {
  grep -F "\"event\":\"$2\"" "$1/journal.jsonl" | grep -E "\"run\":$3[,}]" |
    grep -qE "\"attempt\":$4[,}]"
}

# The number of journal events EVENT of run RUN (any attempt): count_events DIR EVENT RUN.
count_events() {
  grep -F "\"event\":\"$2\"" "$1/journal.jsonl" | grep -cE "\"run\":$3[,}]" || true
}

# Waits (up to 60 s) until an array task's fragment reports that run RUN attempt ATTEMPT began,
# and prints that task as JOB_TASK: began_task DIR RUN ATTEMPT.
began_task() {
  local line
  for _ in $(seq 600); do
    line=$(cat "$1"/slurm/journal/*.jsonl 2>/dev/null | grep -F '"event":"began"' |
           grep -E "\"run\":$2[,}]" | grep -E "\"attempt\":$3[,}]" | head -n 1 || true)
    if [ -n "$line" ]; then
      echo "$line" | grep -o '"task":"[0-9_]*"' | cut -d'"' -f4
      return 0
    fi
    sleep 0.1
  done
  fail "run $2 attempt $3 never began in an array task of $1"
}

# Waits (up to 60 s) until the campaign's jobs.jsonl names N arrays: wait_arrays DIR N.
wait_arrays() {
  for _ in $(seq 600); do
    [ "$(grep -c '"kind":"array"' "$1/slurm/jobs.jsonl" 2>/dev/null || true)" -ge "$2" ] && return 0
    sleep 0.1
  done
  fail "$1: fewer than $2 arrays submitted"
}

# The inode and mtime of run files FIRST..LAST (stamps DIR FIRST LAST), to show they were not rewritten.
stamps() {
  local id
  for id in $(seq "$2" "$3"); do stat -c '%n %i %Y.%y' "$1/runs/$(printf '%06d.h5' "$id")"; done
}
