#!/usr/bin/env python3
"""Fingerprints of everything the examples produce, to prove a refactor changed no result.

    example_fingerprints.py run ROTORSWEEP OUT [--runs N] [--workers W]
        flies every template scenario (`rotorsweep sim`) and runs + reports every example campaign
        (the first N runs of each, all runs without --runs) into OUT, then writes OUT/fingerprints.txt
    example_fingerprints.py compare EXPECTED ACTUAL
        compares two fingerprint files (or two OUT folders) and names every file that differs;
        exit 1 if any does
    example_fingerprints.py explain FILE_A FILE_B
        for two HDF5 or JSON files whose fingerprints differ, the first objects that differ

A fingerprint is the SHA-256 of a file's content in canonical form: every HDF5 dataset (its type,
shape and raw bytes) and every attribute; every JSON value; every CSV line. Only the provenance that
must differ between two builds or two folders is left out: the tool version and git revision, wall
times and timestamps, the absolute output folder and repository (replaced by "$OUT" and "$REPO"),
and the campaign hash (a digest of campaign.json, which is fingerprinted with its paths replaced). Everything a run
computed is in, bit for bit: a changed last digit of one sample changes the fingerprint.

Needs h5py: run it with the interpreter that imports it (Debian's /usr/bin/python3).
"""
import argparse
import hashlib
import json
import os
import pathlib
import subprocess
import sys

import numpy as np

try:
    import h5py
except ImportError:  # pragma: no cover - reported to the user
    sys.exit("example_fingerprints.py needs h5py (Debian: python3-h5py, run with /usr/bin/python3)")

REPO = pathlib.Path(__file__).resolve().parents[2]

# Provenance: names whose values legitimately differ between two builds of the same results.
VOLATILE_KEYS = {
    "tool_version", "git_revision", "wall_time", "campaign_created", "reduced_at",
    "campaign_git_revision", "reduce_git_revision", "campaign_tool_version", "reduce_tool_version",
    "created", "started", "finished", "time_utc",
    # The campaign hash covers the normalised campaign, which names its table files by absolute
    # path: it differs between two checkouts. Its input, campaign.json, is fingerprinted itself.
    "campaign_hash", "hash",
}


def canonical_text(text, out):
    return text.replace(str(out), "$OUT").replace(str(REPO), "$REPO")


def hash_h5(path, out):
    h = hashlib.sha256()

    def attrs(obj):
        for k in sorted(obj.attrs.keys()):
            if k in VOLATILE_KEYS:
                continue
            v = obj.attrs[k]
            h.update(f"@{k}:".encode())
            if isinstance(v, bytes):
                v = v.decode("utf-8", "replace")
            if isinstance(v, str):
                h.update(canonical_text(v, out).encode())
            else:
                a = np.asarray(v)
                h.update(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes())

    def visit(name, obj):
        if os.path.basename(name) in VOLATILE_KEYS:
            return
        h.update(f"\n{name}:".encode())
        attrs(obj)
        if isinstance(obj, h5py.Dataset):
            data = obj[()]
            if obj.dtype.kind == "O" or h5py.check_string_dtype(obj.dtype) is not None:
                items = np.asarray(data, dtype=object).ravel().tolist() if np.ndim(data) else [data]
                for s in items:
                    if isinstance(s, bytes):
                        s = s.decode("utf-8", "replace")
                    h.update(canonical_text(str(s), out).encode() + b"\0")
            else:
                a = np.asarray(data)
                h.update(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes())

    with h5py.File(path, "r") as f:
        attrs(f)
        f.visititems(visit)
    return h.hexdigest()


def strip_json(v):
    if isinstance(v, dict):
        return {k: strip_json(x) for k, x in v.items() if k not in VOLATILE_KEYS}
    if isinstance(v, list):
        return [strip_json(x) for x in v]
    return v


def hash_json(path, out):
    v = strip_json(json.loads(canonical_text(path.read_text(), out)))
    return hashlib.sha256(json.dumps(v, sort_keys=True).encode()).hexdigest()


def hash_text(path, out):
    return hashlib.sha256(canonical_text(path.read_text(), out).encode()).hexdigest()


def fingerprint(path, out):
    if path.suffix == ".h5":
        return hash_h5(path, out)
    if path.suffix == ".json":
        return hash_json(path, out)
    return hash_text(path, out)


# What is fingerprinted in a campaign folder: every result, not the logs or the journal (times).
CAMPAIGN_FILES = ["campaign.json", "plan.json", "plan.csv", "summary.csv", "summary.h5",
                  "report/report.json"]


def manifest(out):
    out = out.resolve()
    lines = []
    for p in sorted(out.rglob("*")):
        rel = p.relative_to(out).as_posix()
        if not p.is_file():
            continue
        parts = rel.split("/")
        keep = (
            (len(parts) == 1 and p.suffix == ".h5")                       # sim files
            or (len(parts) == 2 and parts[1] in CAMPAIGN_FILES)
            or (len(parts) == 3 and parts[1] == "runs" and p.suffix == ".h5")
            or rel.endswith(tuple("/" + f for f in CAMPAIGN_FILES if "/" in f))
            or (len(parts) == 4 and parts[1:3] == ["report", "trajectories"])
        )
        if keep:
            lines.append(f"{fingerprint(p, out)}  {rel}")
    return lines


def run(args):
    exe = pathlib.Path(args.rotorsweep).resolve()
    out = pathlib.Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)

    def call(*cmd, ok=(0,)):
        r = subprocess.run([str(exe), *map(str, cmd)], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
        if r.returncode not in ok:
            sys.exit(f"{' '.join(map(str, cmd))}: exit {r.returncode}\n{r.stderr}")

    for s in sorted((REPO / "templates" / "scenarios").glob("*.json")):
        call("sim", s, "--out", out / f"{s.stem}.h5", ok=(0, 3))
    for c in sorted((REPO / "examples").glob("*/campaign.json")):
        d = out / c.parent.name
        extra = ["--set", f"/sampling/runs={args.runs}"] if args.runs else []
        call("run", c, "--out", d, "--workers", args.workers, "--progress", "plain", *extra,
             ok=(0, 3))
        call("report", d, ok=(0, 3, 4))
    lines = manifest(out)
    (out / "fingerprints.txt").write_text("\n".join(lines) + "\n")
    print(f"{len(lines)} files fingerprinted: {out / 'fingerprints.txt'}")


def read_manifest(p):
    p = pathlib.Path(p)
    if p.is_dir():
        p = p / "fingerprints.txt"
    rows = {}
    for line in p.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            digest, rel = line.split(None, 1)
            rows[rel] = digest
    return rows


def compare(args):
    a, b = read_manifest(args.expected), read_manifest(args.actual)
    bad = 0
    for rel in sorted(set(a) | set(b)):
        if rel not in b:
            print(f"missing   {rel}")
        elif rel not in a:
            print(f"extra     {rel}")
        elif a[rel] != b[rel]:
            print(f"differs   {rel}")
        else:
            continue
        bad += 1
    print(f"{len(a)} expected, {len(b)} produced, {bad} differ")
    return 1 if bad else 0


def explain(args):
    pa, pb = pathlib.Path(args.a), pathlib.Path(args.b)
    if pa.suffix == ".h5":
        fa, fb = h5py.File(pa, "r"), h5py.File(pb, "r")
        names = set()
        fa.visit(names.add)
        fb.visit(names.add)
        shown = 0
        for n in sorted(names):
            if n not in fa or n not in fb:
                print(f"only in one: {n}")
                shown += 1
            elif isinstance(fa[n], h5py.Dataset):
                x, y = fa[n][()], fb[n][()]
                if np.asarray(x).shape != np.asarray(y).shape or not np.array_equal(
                        np.asarray(x), np.asarray(y)):
                    print(f"dataset {n}: {np.asarray(x).ravel()[:4]} vs {np.asarray(y).ravel()[:4]}")
                    shown += 1
            if shown >= 20:
                break
    else:
        print(subprocess.run(["diff", str(pa), str(pb)], capture_output=True, text=True).stdout[:4000])
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("rotorsweep")
    r.add_argument("out")
    r.add_argument("--runs", type=int, default=0)
    r.add_argument("--workers", type=int, default=2)
    c = sub.add_parser("compare")
    c.add_argument("expected")
    c.add_argument("actual")
    e = sub.add_parser("explain")
    e.add_argument("a")
    e.add_argument("b")
    args = ap.parse_args()
    if args.cmd == "run":
        run(args)
        return 0
    if args.cmd == "compare":
        return compare(args)
    return explain(args)


if __name__ == "__main__":
    sys.exit(main())
