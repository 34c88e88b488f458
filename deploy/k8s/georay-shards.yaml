# A georay plan as a Kubernetes Indexed Job: one pod per task, index in JOB_COMPLETION_INDEX
# (0-based, set by Kubernetes), read by `georay run-shard` through the same resolver as
# `georay render`. Set `completions` to the plan's task count ("tasks" in PLAN.json; `georay plan`
# prints it) and `parallelism` to how many pods may run at once. Every pod mounts the same
# ReadWriteMany volume at the same path the plan was written with (plans hold absolute paths),
# e.g. plan on a workstation with the share mounted at /data, then apply this.
# Tiles are idempotent: a pod that is killed and restarted (or the whole Job deleted and
# applied again) skips finished tiles and rewrites the rest to the same bytes.
# See deploy/k8s/README.md; merge with georay-merge.yaml afterwards.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: georay-corridor
spec:
  accessModes: ["ReadWriteMany"]   # NFS, CephFS, EFS, Filestore...: every pod reads and writes it
  resources:
    requests:
      storage: 500Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: georay-shards
spec:
  completionMode: Indexed
  completions: 4          # = number of tasks in the plan
  parallelism: 4          # pods at once
  backoffLimitPerIndex: 3 # retries per task (Kubernetes >= 1.29); older clusters: backoffLimit
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: run-shard
          image: ghcr.io/example/georay:latest   # an image with the georay binary on PATH
          command: ["georay", "run-shard", "/data/job/plan.json", "--backend", "cpu", "--json"]
          env:
            - name: RUST_LOG
              value: warn
          resources:
            requests: {cpu: "2", memory: 2Gi}   # a 100 m tile of the 100 km simulated corridor peaked at 618 MiB (docs/scale_out.md)
            limits: {memory: 4Gi}
          volumeMounts:
            - {name: corridor, mountPath: /data}
      volumes:
        - name: corridor
          persistentVolumeClaim: {claimName: georay-corridor}
