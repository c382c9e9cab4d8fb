# A Kubernetes Indexed Job: 8 pods, each running the shard JOB_COMPLETION_INDEX of 8 (wmr reads
# the variable; --shards says how many), writing to a shared volume; a second Job merges them
# once the first completes (kubectl wait --for=condition=complete job/wmr-sweep).
# The image is any image with wmr on its PATH and the sweep file under /work.
apiVersion: batch/v1
kind: Job
metadata:
  name: wmr-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: wmr:latest
          workingDir: /work
          command: ["sh", "-c"]
          args:
            - wmr sweep examples/sweep/lecture-wheels.toml --shards 8 --out /results/shards/$JOB_COMPLETION_INDEX --renderer cpu
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: wmr-results }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: wmr-sweep-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: wmr:latest
          command: ["sh", "-c"]
          args:
            - wmr sweep merge /results/shards/* --out /results/sweep --renderer cpu
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: wmr-results }
