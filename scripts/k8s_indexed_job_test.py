#!/usr/bin/env python3
"""deploy/k8s/ checked without a cluster (none can run here: no kind/k3s, no container runtime).

1. Structure: the manifests parse (PyYAML); the shards Job is `completionMode: Indexed` with
   `restartPolicy: Never`, its command is `georay run-shard PLAN` with no --index/--all (so the
   index is the JOB_COMPLETION_INDEX the Job controller sets), and it and the merge Job mount the
   same ReadWriteMany claim at the same path, under which both name the same plan.
2. The Indexed Job's contract played locally: a 4-task plan on a folder standing in for the volume
   (the manifests' mountPath mapped to it), `completions` checked equal to the plan's task count,
   each index 0..completions-1 run once as the pod would run it (the container's command, env
   JOB_COMPLETION_INDEX=i, at most `parallelism` at a time), one index killed midway and rerun
   (the Job's per-index retry), then the merge Job's command; the result must equal
   single-process `georay colorize` byte for byte.

What this does not run: the Kubernetes API server, the Job controller, the scheduler, image pulls
and the volume driver.

Usage: scripts/k8s_indexed_job_test.py [GEORAY_BINARY]   (default target/release/georay)
"""

import filecmp
import json
import os
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GEORAY = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(ROOT, "target/release/georay")
PLAN_TASKS = 4
WIN = ["--time-window-s", "0.4", "--occluder-window-s", "0.2", "--chunk-points", "20000"]


def fail(message):
    print(f"k8s_indexed_job_test: FAILED: {message}", file=sys.stderr)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def load(name):
    with open(os.path.join(ROOT, "deploy/k8s", name)) as f:
        return [d for d in yaml.safe_load_all(f) if d]


def job_parts(doc):
    pod = doc["spec"]["template"]["spec"]
    check(len(pod["containers"]) == 1, f"{doc['metadata']['name']}: one container expected")
    container = pod["containers"][0]
    mounts = {m["name"]: m["mountPath"] for m in container.get("volumeMounts", [])}
    claims = {v["name"]: v["persistentVolumeClaim"]["claimName"] for v in pod["volumes"] if "persistentVolumeClaim" in v}
    check(len(mounts) == 1, f"{doc['metadata']['name']}: one volume mount expected, got {mounts}")
    (volume, mount_path), = mounts.items()
    check(volume in claims, f"{doc['metadata']['name']}: mount {volume} is not a PVC volume")
    return pod, container, mount_path, claims[volume]


def structure():
    shards_docs, merge_docs = load("georay-shards.yaml"), load("georay-merge.yaml")
    pvcs = {d["metadata"]["name"]: d for d in shards_docs if d["kind"] == "PersistentVolumeClaim"}
    jobs = [d for d in shards_docs if d["kind"] == "Job"]
    check(len(jobs) == 1, "georay-shards.yaml: exactly one Job")
    job = jobs[0]
    check(job["apiVersion"] == "batch/v1", "shards Job apiVersion batch/v1")
    spec = job["spec"]
    check(spec.get("completionMode") == "Indexed", "shards Job: completionMode Indexed")
    check(isinstance(spec.get("completions"), int) and spec["completions"] >= 1, "shards Job: completions")
    check(1 <= spec.get("parallelism", 1) <= spec["completions"], "shards Job: 1 <= parallelism <= completions")
    pod, container, mount, claim = job_parts(job)
    check(pod.get("restartPolicy") == "Never", "shards pod: restartPolicy Never (retries per index)")
    command = container["command"] + container.get("args", [])
    check(command[:2] == ["georay", "run-shard"], f"shards command runs georay run-shard: {command}")
    check("--index" not in command and "--all" not in command,
          "shards command must leave the index to JOB_COMPLETION_INDEX (no --index / --all)")
    env = {e["name"] for e in container.get("env", [])}
    check("JOB_COMPLETION_INDEX" not in env, "JOB_COMPLETION_INDEX is set by the Job controller, not the manifest")
    plan = command[2]
    check(plan.startswith(mount.rstrip("/") + "/"), f"plan {plan} is not on the shared volume {mount}")
    check(claim in pvcs, f"claim {claim} is not defined in georay-shards.yaml")
    check("ReadWriteMany" in pvcs[claim]["spec"]["accessModes"], "the shared claim must be ReadWriteMany")
    merge_jobs = [d for d in merge_docs if d["kind"] == "Job"]
    check(len(merge_jobs) == 1, "georay-merge.yaml: exactly one Job")
    _, merge_container, merge_mount, merge_claim = job_parts(merge_jobs[0])
    merge_command = merge_container["command"] + merge_container.get("args", [])
    check(merge_command[:3] == ["georay", "merge", plan], f"merge command merges {plan}: {merge_command}")
    check((merge_mount, merge_claim) == (mount, claim), "merge Job mounts the shards' claim at the same path")
    return spec, command, merge_command, mount


def run(args, env=None, check_rc=True):
    p = subprocess.run(args, env=env, capture_output=True, text=True)
    if check_rc and p.returncode != 0:
        fail(f"{' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return p


def main():
    start = time.time()
    check(os.access(GEORAY, os.X_OK), f"{GEORAY} is not an executable (cargo build --release first)")
    spec, command, merge_command, mount = structure()
    with tempfile.TemporaryDirectory(prefix="georay_k8s.") as vol:
        # The volume: the project and the plan where the manifests expect them (mountPath -> vol).
        local = lambda a: vol + a[len(mount.rstrip("/")):] if a.startswith(mount.rstrip("/") + "/") else a
        plan = local(command[2])
        os.makedirs(os.path.dirname(plan), exist_ok=True)
        sim = os.path.join(vol, "sim")
        run([GEORAY, "sim", "--length-m", "50", "--no-kitti", "--image-size-px", "320", "200", "--out", sim])
        single = os.path.join(vol, "single.laz")
        run([GEORAY, "colorize", f"{sim}/project.toml", "--out", single, "--backend", "cpu"] + WIN)
        # The plan the manifest is written for: 4 tasks (its `completions: 4`), planned independently.
        run([GEORAY, "plan", f"{sim}/project.toml", "--tile-m", "6", "--buffer-m", "2", "--tasks", str(PLAN_TASKS)]
            + WIN + ["--out", plan])
        tasks = spec["completions"]
        with open(plan) as f:
            planned = len(json.load(f)["tasks"])
        check(planned == tasks, f"completions {tasks} != the plan's {planned} tasks")

        # The controller's contract: every index once, JOB_COMPLETION_INDEX set, `parallelism` at once.
        pod_command = [GEORAY if a == "georay" else local(a) for a in command]
        env = dict(os.environ, JOB_COMPLETION_INDEX="0")
        # Index 0 is killed midway first (its pod dies), then retried like backoffLimitPerIndex does.
        victim = subprocess.Popen(pod_command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)
        victim.kill()
        victim.wait()
        pending = list(range(tasks))
        while pending:
            batch, pending = pending[:spec.get("parallelism", 1)], pending[spec.get("parallelism", 1):]
            pods = [(i, subprocess.Popen(pod_command, env=dict(os.environ, JOB_COMPLETION_INDEX=str(i)),
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)) for i in batch]
            for i, p in pods:
                out, err = p.communicate(timeout=600)
                check(p.returncode == 0, f"index {i}: exit {p.returncode}: {err.strip()}")
                summary = json.loads(out)[0]
                check(summary["task"] == i and summary["tasks"] == tasks, f"index {i} ran task {summary['task']}")
        # An index beyond completions is refused.
        p = run(pod_command, env=dict(os.environ, JOB_COMPLETION_INDEX=str(tasks)), check_rc=False)
        check(p.returncode != 0 and "below the count" in p.stderr, f"index {tasks} not refused: {p.stderr}")
        run([GEORAY if a == "georay" else local(a) for a in merge_command])
        merged = local(merge_command[merge_command.index("--out") + 1])
        check(filecmp.cmp(single, merged, shallow=False), "merged output differs from single-process colorize")
    print(f"k8s_indexed_job_test: OK: manifest structure; {tasks} indices (one killed and retried) merged "
          f"byte-identical to single-process colorize in {time.time() - start:.0f} s")


if __name__ == "__main__":
    main()
