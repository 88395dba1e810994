# Nightly `trasse batch` on Kubernetes: an Indexed Job of 4 workers, each converting
# its shard of the drives (`--shard $JOB_COMPLETION_INDEX/4`, assigned by drive id) into
# one network database. Every drive is converted by exactly one worker; a worker that
# dies is restarted by the Job (backoffLimitPerIndex) and skips what is already in the
# database. Change the 4 in all three places together (completions, parallelism,
# --shard); tests/cluster.rs checks that they agree.
#
# Storage: /data is one ReadWriteMany volume with the drives under /data/drives and
# the outputs in /data/network. The database is a GeoPackage (SQLite): the workers take
# turns on it through the lock file .network.gpkg.lock beside it, which needs a
# filesystem with working POSIX locks (CephFS, a local disk; not NFS without locking).
#
#   kubectl apply -f examples/cluster/kubernetes-indexed-job.yaml
#   kubectl logs -l job-name=trasse-nightly --prefix
apiVersion: batch/v1
kind: Job
metadata:
  name: trasse-nightly
  labels:
    app: trasse
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    metadata:
      labels:
        app: trasse
    spec:
      restartPolicy: Never
      containers:
        - name: trasse
          # An image with the `trasse` binary on its PATH (built from this repository
          # with `cargo build --release`; the default build needs no system library).
          image: registry.example.org/trasse:latest
          command: ["sh", "-c"]
          args:
            - >-
              exec trasse batch /data/drives --out /data/network --db /data/network/network.gpkg
              --jobs 2 --quiet --shard "$JOB_COMPLETION_INDEX/4"
              --summary "/data/network/summary-shard-$JOB_COMPLETION_INDEX.json"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: trasse-data
