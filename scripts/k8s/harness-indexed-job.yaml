# UNTESTED: documentation only (no Kubernetes cluster was available to test
# it; the supported and tested way past one machine is scripts/slurm/).
#
# A sweep as a Kubernetes Indexed Job: completion index I of N runs
# `harness run --shard I/N` into /data/shards/shard-I on a shared volume;
# when the Job has completed, run the merge (the second manifest below, or
# `harness merge /data/shards/shard-{0..N-1} --out /data/merged` by hand).
# Replace the image (one holding the harness binary and the scenarios), the
# volume claim, N (completions and the --shard argument's N) and the run's
# arguments.
apiVersion: batch/v1
kind: Job
metadata:
  name: harness-sweep
spec:
  completionMode: Indexed
  completions: 8           # N shards
  parallelism: 8
  backoffLimit: 0          # a shard that fails (exit 1 or 2) is not retried blindly
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.invalid/grasp-harness:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              harness --jobs 2 run --shard "$JOB_COMPLETION_INDEX/8"
              --out "/data/shards/shard-$JOB_COMPLETION_INDEX"
              --compact --no-sim /data/scenarios/sweep.toml
          resources:
            requests: { cpu: "2", memory: 512Mi }
            limits: { memory: 1Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: harness-data }   # ReadWriteMany
---
# The merge, once harness-sweep has completed
# (kubectl wait --for=condition=complete job/harness-sweep --timeout=1h).
apiVersion: batch/v1
kind: Job
metadata:
  name: harness-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.invalid/grasp-harness:latest
          command: ["/bin/sh", "-c"]
          args:
            # every shard folder (merge checks that all 8 are there, each once)
            - harness merge /data/shards/shard-* --out /data/merged
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: harness-data }
