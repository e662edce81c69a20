# gnprl sweep on Kubernetes: a PVC holding the sweep dir, a one-off plan Job,
# the Indexed Job that runs the shards, and a one-off merge Job.
# Each object carries a `gnprl.dev/step` label so the steps can be applied in
# order from this one file (see deploy/README.md):
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml -l 'gnprl.dev/step in (storage,plan)'
#   kubectl wait --for=condition=complete --timeout=10m job/gnprl-sweep-plan
#   kubectl apply -f deploy/k8s/sweep-job.yaml -l gnprl.dev/step=run
#   kubectl wait --for=condition=complete --timeout=24h job/gnprl-sweep
#   kubectl apply -f deploy/k8s/sweep-job.yaml -l gnprl.dev/step=merge
#   kubectl logs job/gnprl-sweep-merge
#
# Before applying, edit:
#   * image: ghcr.io/example/gnprl:latest is a placeholder; the image needs the
#     `gnprl` binary on PATH and the sweep spec (here /spec/sweep.toml, e.g.
#     baked into the image or mounted from a ConfigMap -- see the plan Job).
#   * completions / GNPRL_SHARDS of the run Job: they MUST be equal. Pod k
#     (JOB_COMPLETION_INDEX=k) runs every run i with i % GNPRL_SHARDS == k.
#     Use completions = number of runs (what `gnprl sweep plan` prints) for one
#     run per pod, or fewer to batch runs. parallelism = pods at once.
#   * storageClassName / size of the PVC. Pods of the run Job may land on
#     different nodes, so the PVC must be ReadWriteMany (NFS, CephFS, EFS,
#     Filestore, ...). On a single-node cluster ReadWriteOnce is enough.
#
# Reruns are safe: finished runs are skipped, so deleting and re-applying the
# run Job only redoes what is missing.
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: gnprl-sweep
  labels:
    app.kubernetes.io/name: gnprl-sweep
    gnprl.dev/step: storage
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client
  resources:
    requests:
      storage: 10Gi
---
# Step 1: write the run list into /sweep/run (once).
apiVersion: batch/v1
kind: Job
metadata:
  name: gnprl-sweep-plan
  labels:
    app.kubernetes.io/name: gnprl-sweep
    gnprl.dev/step: plan
spec:
  backoffLimit: 0
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: gnprl-sweep
        gnprl.dev/step: plan
    spec:
      restartPolicy: Never
      containers:
        - name: plan
          image: ghcr.io/example/gnprl:latest
          command: ["gnprl", "sweep", "plan", "--spec", "/spec/sweep.toml", "--out", "/sweep/run"]
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: sweep, mountPath: /sweep}
            - {name: spec, mountPath: /spec, readOnly: true}
      volumes:
        - name: sweep
          persistentVolumeClaim: {claimName: gnprl-sweep}
        # The spec (and any base configuration or arena file it names, relative to it) comes
        # from a ConfigMap:
        #   kubectl create configmap gnprl-sweep-spec --from-file=sweep.toml=SWEEP.toml [--from-file=base.toml=...]
        # If the image carries the spec under /spec instead, delete this volume and its mount.
        - name: spec
          configMap: {name: gnprl-sweep-spec}
---
# Step 2: the shards. Indexed Job: pod k gets JOB_COMPLETION_INDEX=k.
apiVersion: batch/v1
kind: Job
metadata:
  name: gnprl-sweep
  labels:
    app.kubernetes.io/name: gnprl-sweep
    gnprl.dev/step: run
spec:
  completionMode: Indexed
  completions: 8       # number of shards; keep equal to GNPRL_SHARDS below
  parallelism: 4       # pods running at the same time
  # Retry each index separately (a failing shard does not burn the retries of
  # the others, and the other indexes keep going). Needs Kubernetes >= 1.29
  # (beta, on by default; GA in 1.33). On older clusters delete this line and
  # rely on backoffLimit (shared by all indexes) instead.
  backoffLimitPerIndex: 2
  # maxFailedIndexes: 4  # optionally give up early when this many shards failed for good
  # Pods evicted by node drains / preemption do not count as failures (k8s >= 1.26).
  podFailurePolicy:
    rules:
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
            status: "True"
  # activeDeadlineSeconds: 86400
  ttlSecondsAfterFinished: 604800
  template:
    metadata:
      labels:
        app.kubernetes.io/name: gnprl-sweep
        gnprl.dev/step: run
    spec:
      restartPolicy: Never   # required by backoffLimitPerIndex; a failed pod is replaced by a new one
      containers:
        - name: run
          image: ghcr.io/example/gnprl:latest
          # No --index/--shard: gnprl reads JOB_COMPLETION_INDEX and GNPRL_SHARDS.
          command: ["gnprl", "sweep", "run", "--dir", "/sweep/run"]
          env:
            - name: GNPRL_SHARDS
              value: "8"     # == spec.completions
            # rayon threads; match the CPU limit (the node's core count is usually larger).
            - name: RAYON_NUM_THREADS
              value: "2"
          # An arena file named by the spec is resolved to an absolute path when planning: keep
          # it at the same path in every pod (e.g. in the image, or on the PVC).
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: sweep, mountPath: /sweep}
      volumes:
        - name: sweep
          persistentVolumeClaim: {claimName: gnprl-sweep}
---
# Step 3: summary.csv, tables and plots into /sweep/run; fails (non-zero) if runs are missing.
apiVersion: batch/v1
kind: Job
metadata:
  name: gnprl-sweep-merge
  labels:
    app.kubernetes.io/name: gnprl-sweep
    gnprl.dev/step: merge
spec:
  backoffLimit: 0
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: gnprl-sweep
        gnprl.dev/step: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: ghcr.io/example/gnprl:latest
          command: ["sh", "-c", "gnprl sweep status --dir /sweep/run; exec gnprl sweep merge --dir /sweep/run"]
          resources:
            requests: {cpu: "1", memory: 512Mi}
            limits: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - {name: sweep, mountPath: /sweep}
      volumes:
        - name: sweep
          persistentVolumeClaim: {claimName: gnprl-sweep}
