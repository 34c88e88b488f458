# After georay-shards completes: one pod merges the tiles into the corridor's LAZ (byte-identical to
# a single-process `georay colorize`) and an index of the per-tile LAZ files. It names any tile
# that is missing and exits 3, so it is safe to run early.
apiVersion: batch/v1
kind: Job
metadata:
  name: georay-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: ghcr.io/example/georay:latest
          command: ["georay", "merge", "/data/job/plan.json", "--out", "/data/job/corridor_colorized.laz",
                    "--tile-index", "/data/job/tiles_index.json", "--json"]
          volumeMounts:
            - {name: corridor, mountPath: /data}
      volumes:
        - name: corridor
          persistentVolumeClaim: {claimName: georay-corridor}
