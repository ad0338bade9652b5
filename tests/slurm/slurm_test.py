#!/usr/bin/env python3
"""`ibatm slurm` on a real one-node Slurm (tests/slurm/slurm_cluster.py).

  array     a 4-task array over a 40-variant sweep, then its collect job: metrics.csv
            equals a single process's in every column but times and hosts; provenance
            lists the four shards.
  resubmit  one task killed midway (SIGKILL to its process after 3 records): the collect
            job never runs over a partial table;
            the task resubmitted alone resumes (keeps what it had, renders the rest)
            and its collect job completes the table, nothing lost or duplicated.

Exit 77 (ctest's skip) with a message where the daemons cannot start.
"""

import argparse
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from slurm_cluster import SKIP, ClusterUnavailable, SlurmCluster  # noqa: E402

TASKS = 4
# Columns that say when, where or in which walk (a batch's id and size, and the samples its
# shared walk evaluated), not what: left out of the comparison.
IGNORED = {"render_ms", "batch", "batch_size", "batch_ms", "samples", "host", "shard"}


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in r.items() if k not in IGNORED and not k.endswith("_ms")} for r in rows]


def first_difference(got, want):
    """The first row and columns where two tables differ, for the failure message."""
    for g, w in zip(got, want):
        if g != w:
            return {k: (g.get(k), w.get(k)) for k in set(g) | set(w) if g.get(k) != w.get(k)}
    return f"{len(got)} rows against {len(want)}"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def experiment_name(experiment):
    with open(experiment) as f:
        return next(l.split(":", 1)[1].strip() for l in f if l.startswith("experiment:"))


def single_process_table(ibatm, experiment, work, extra):
    subprocess.run([ibatm, "run", experiment, "--out", os.path.join(work, "single"), "--no-plots"] + extra,
                   check=True, capture_output=True)
    return table(os.path.join(work, "single", experiment_name(experiment), "metrics.csv"))


def submit(cluster, ibatm, experiment, out, extra, array=None):
    argv = [ibatm, "slurm", experiment, "--tasks", str(TASKS), "--out", out, "--no-plots", "--submit"] + extra
    if array is not None:
        argv += ["--array", array]
    text = cluster.run(argv)
    line = next(l for l in text.splitlines() if l.startswith("array job "))
    words = line.replace(",", " ").split()
    return words[2], words[words.index("collect") + 2]  # "array job A (tasks ...), collect job C (...)"


def records_of(exp_dir):
    """{variant: metrics.json} of every finished render."""
    out = {}
    for name in os.listdir(exp_dir):
        rec = os.path.join(exp_dir, name, "metrics.json")
        if os.path.isfile(rec):
            with open(rec) as f:
                out[name] = json.load(f)
    return out


def test_array(cluster, ibatm, experiment, work, extra):
    out = os.path.join(work, "cluster")
    t0 = time.time()
    array_id, collect_id = submit(cluster, ibatm, experiment, out, extra)
    states = cluster.wait_done([array_id, collect_id], seconds=600)
    t_array = time.time() - t0
    check(all(s == "COMPLETED" for s in states.values()), f"jobs did not all complete: {states}")
    exp_dir = os.path.join(out, experiment_name(experiment))
    t0 = time.time()
    got, want = table(os.path.join(exp_dir, "metrics.csv")), single_process_table(ibatm, experiment, work, extra)
    t_single = time.time() - t0
    rows = len(want)
    check(rows == 40 or not experiment.endswith("sweep40.yaml"), f"the single run has {rows} rows, not 40")
    check(got == want, f"the array's metrics.csv differs from the single process's: {first_difference(got, want)}")
    with open(os.path.join(exp_dir, "provenance.json")) as f:
        prov = json.load(f)
    check(prov["renders"]["rendered"] == 0 and prov["renders"]["skipped"] == rows,
          f"the collect job rendered: {prov['renders']}")
    shards = prov["shards"]
    check(sorted(shards) == [f"{i}/{TASKS}" for i in range(TASKS)], f"provenance's shards: {sorted(shards)}")
    check(sum(s["records"] for s in shards.values()) == rows, f"the shards' records do not add up to {rows}")
    check(all(s["last_run"].get("SLURM_ARRAY_JOB_ID") == array_id for s in shards.values()),
          "a shard report lacks the array's job id")
    # Balanced by cost: the sweep's renders cost the same, so a quarter each (+ the reference).
    counts = sorted(s["last_run"]["assigned"] for s in shards.values())
    check(counts[0] >= rows // TASKS and counts[-1] <= -(-rows // TASKS) + 1, f"shares {counts}")
    print(f"array {array_id} and collect {collect_id}: {rows} rows equal to one process's in every column "
          f"but times; shards assigned {counts}; array + collect {t_array:.1f} s, one process {t_single:.1f} s")


def test_resubmit(cluster, ibatm, experiment, work, extra):
    # The experiment (sweep_steps.yaml) is many walks, so that a task can be stopped midway.
    out = os.path.join(work, "cluster")
    exp_dir = os.path.join(out, experiment_name(experiment))
    victim = 1
    array_id, collect_id = submit(cluster, ibatm, experiment, out, extra)
    task = f"{array_id}_{victim}"
    shard = f"{victim}/{TASKS}"

    def victim_records():
        n = 0
        for name in os.listdir(exp_dir) if os.path.isdir(exp_dir) else []:
            try:
                with open(os.path.join(exp_dir, name, "metrics.json")) as f:
                    n += json.load(f).get("shard") == shard
            except (OSError, ValueError):
                pass
        return n

    def victim_pid():
        """The process holding the victim shard's lock (experiments/cluster/experiment_lock.h)."""
        lock = os.path.join(exp_dir, f".lock.shard-{victim}-of-{TASKS}")
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                if any(os.readlink(f"/proc/{pid}/fd/{fd}") == lock for fd in os.listdir(f"/proc/{pid}/fd")):
                    return int(pid)
            except OSError:
                pass
        return None

    # Kill the task's process itself (as a node failure or the OOM killer would) the
    # moment its third record lands (the reference, then its own variants): scancel's
    # round trip could let it finish first.
    end = time.time() + 90
    pid = None
    while pid is None:
        check(time.time() < end, "the victim task did not start in 90 s")
        check(cluster.job_states(array_id).get(task) in (None, "PENDING", "RUNNING"),
              "the victim ended before it was seen running")
        pid = victim_pid()
        time.sleep(0.05)
    while victim_records() < 3:
        check(time.time() < end, "the victim task wrote no record in 90 s")
        time.sleep(0.002)
    os.kill(pid, signal.SIGKILL)
    states = cluster.wait_done([array_id, collect_id])
    before = victim_records()
    check(states.get(task) == "FAILED", f"the killed task is {states.get(task)}")
    check(states.get(collect_id) in ("NEVER", "CANCELLED"), f"the collect job ran after a failed task: {states}")
    cluster.run(["scancel", collect_id])  # as a user would: it waits for a dependency that cannot be met
    check(not os.path.exists(os.path.join(exp_dir, "metrics.csv")), "a table was written from a partial array")
    check(not os.path.exists(os.path.join(exp_dir, "shards", f"{victim}-of-{TASKS}.json")),
          "the killed shard wrote its report: it was not stopped midway")
    print(f"task {task} killed after {before} of its records; collect job {states.get(collect_id)}")

    again_id, collect2_id = submit(cluster, ibatm, experiment, out, extra, array=str(victim))
    states = cluster.wait_done([again_id, collect2_id])
    check(all(s == "COMPLETED" for s in states.values()), f"the resubmission did not complete: {states}")
    with open(os.path.join(exp_dir, "shards", f"{victim}-of-{TASKS}.json")) as f:
        rep = json.load(f)
    check(rep["skipped"] >= before and rep["rendered"] >= 1,
          f"the resubmitted task did not resume: {rep} after {before} records")
    check(rep["skipped"] + rep["rendered"] + rep["copied"] == rep["assigned"], f"its counts do not add up: {rep}")
    got, want = table(os.path.join(exp_dir, "metrics.csv")), single_process_table(ibatm, experiment, work, extra)
    names = [r["name"] for r in got]
    check(len(names) == len(want) and len(set(names)) == len(want), f"{len(names)} rows, {len(set(names))} names")
    check(got == want, f"the table differs from one process's: {first_difference(got, want)}")
    check(len(records_of(exp_dir)) == len(want), "not every variant has its record")
    print(f"resubmitted as {again_id}: kept {rep['skipped']}, rendered {rep['rendered']}; "
          f"collect {collect2_id}: {len(want)} rows, as one process's")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("test", choices=["array", "resubmit"])
    ap.add_argument("--ibatm", required=True)
    ap.add_argument("--experiment", required=True)
    ap.add_argument("--data-root", help="for experiments with data: volumes")
    a = ap.parse_args()
    extra = ["--data-root", os.path.abspath(a.data_root)] if a.data_root else []
    ibatm, experiment = os.path.abspath(a.ibatm), os.path.abspath(a.experiment)
    work = tempfile.mkdtemp(prefix="ibatm_slurm_test_")
    try:
        with SlurmCluster() as cluster:
            {"array": test_array, "resubmit": test_resubmit}[a.test](cluster, ibatm, experiment, work, extra)
    except ClusterUnavailable as e:
        print(f"SKIP: a one-node Slurm cannot start here: {e}")
        return SKIP
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
