# A rollsim sweep on Kubernetes: an Indexed Job runs the N shards (pod
# index JOB_COMPLETION_INDEX = 0..N-1 runs `--shard K/N` with
# K = JOB_COMPLETION_INDEX + 1), each writing /data/shard-K on a shared
# volume; when the Job is complete, the merge Job below joins the slices
# (`rollsim merge`) into /data/merged, exactly the files one unsharded sweep
# writes. Kubernetes has no job dependencies: apply the second Job after
#
#   kubectl apply -f k8s-indexed-job.yaml -l part=shards
#   kubectl wait --for=condition=complete --timeout=24h job/rollsim-sweep-shards
#   kubectl apply -f k8s-indexed-job.yaml -l part=merge
#
# The image is one you build with rollsim installed as /usr/local/bin/rollsim
# and its scenarios/ in /opt/rollsim (e.g. `cargo install --path . --root
# /usr/local` in a Debian image); the volume claim `rollsim-data` must be
# ReadWriteMany. A failed pod is retried (backoffLimitPerIndex): a sweep
# slice continues where it stopped. An adversarial campaign works the same
# with `design --adversarial N --shard K/N --out /data/shard-K`.
apiVersion: batch/v1
kind: Job
metadata:
  name: rollsim-sweep-shards
  labels:
    part: shards
spec:
  completionMode: Indexed
  completions: 8          # N, the number of shards
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: rollsim:latest
          workingDir: /opt/rollsim
          env:
            - name: SHARDS
              value: "8"  # N again
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              K=$((JOB_COMPLETION_INDEX + 1))
              exec rollsim sweep scenarios/pylon_course.toml \
                --set initial.speed_kmh=60:100:2 --set vehicle.h=1.0:2.0:0.05 \
                --controller none,rac-discrete \
                --jobs 2 --shard "$K/$SHARDS" --out "/data/shard-$K"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rollsim-data
---
apiVersion: batch/v1
kind: Job
metadata:
  name: rollsim-sweep-merge
  labels:
    part: merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: rollsim:latest
          workingDir: /opt/rollsim
          command: ["/bin/sh", "-c"]
          args:
            - exec rollsim merge /data/shard-* --out /data/merged
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rollsim-data
