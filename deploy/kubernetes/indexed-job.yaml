# A sharded msd-sweep run as a Kubernetes Indexed Job: pod I evaluates shard
# I of 16 (--shard auto reads JOB_COMPLETION_INDEX; Kubernetes does not
# export the completion count, so --shards repeats `completions`).
#
#     kubectl create configmap msd-sweep-grid --from-file=grid.toml=GRID.toml
#     kubectl apply -f deploy/kubernetes/indexed-job.yaml
#     kubectl wait --for=condition=complete --timeout=24h job/msd-sweep
#
# The dataset directory is on a ReadWriteMany volume shared by the pods.
# Failures: exit 64 (bad command line), 65 (invalid grid), 66 (grid not found)
# and 73 (a part of another grid, or an output that is not a directory) fail
# the whole job at once, since no retry can fix them; any other failure,
# 74 (I/O) among them, is retried up to backoffLimitPerIndex times for its
# index alone, and a pod evicted or preempted (DisruptionTarget) is retried
# without counting. A retried index skips nothing it has not finished: its
# part is written under a temporary name and renamed only when complete.
apiVersion: batch/v1
kind: Job
metadata:
  name: msd-sweep
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 3
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          containerName: msd-sweep
          operator: In
          values: [64, 65, 66, 73]
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: msd-sweep
          image: msd-sweep:latest
          command: ["msd-sweep", "/grid/grid.toml", "--shard", "auto", "--shards", "16", "--threads", "2", "-o", "/data/dataset"]
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: grid
              mountPath: /grid
              readOnly: true
            - name: data
              mountPath: /data
      terminationGracePeriodSeconds: 30
      volumes:
        - name: grid
          configMap:
            name: msd-sweep-grid
        - name: data
          persistentVolumeClaim:
            claimName: msd-sweep-data
