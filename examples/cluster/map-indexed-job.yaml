# A 100 x 100 map of paper-fig as a Kubernetes Indexed Job: 8 pods, pod K computes shard K/8
# (JOB_COMPLETION_INDEX counts from 0, as --shard does) into the shared volume; a Job that
# waits for them merges the shards (README.md, "Where it works: maps").
#
#   kubectl create configmap funnelras-scenario --from-file=examples/paper-fig.json
#   kubectl apply -f examples/cluster/map-indexed-job.yaml -l step=shards
#   kubectl wait --for=condition=complete job/funnelras-map-shards --timeout=1h
#   kubectl apply -f examples/cluster/map-indexed-job.yaml -l step=merge
#
# The image is the repository's Dockerfile (funnelras on PATH); the claim `funnelras-maps` is
# any ReadWriteMany volume. Kubernetes retries a failed index on its own (backoffLimitPerIndex).
apiVersion: batch/v1
kind: Job
metadata:
  name: funnelras-map-shards
  labels: { step: shards }
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: funnelras:latest
          command: ["sh", "-c"]
          args:
            - >-
              funnelras map /scenario/paper-fig.json --grid 100 --quiet
              --shard "${JOB_COMPLETION_INDEX}/8"
              -o "/maps/paper-fig.shard-${JOB_COMPLETION_INDEX}.json"
          resources:
            requests: { cpu: "2", memory: 256Mi }
          volumeMounts:
            - { name: scenario, mountPath: /scenario, readOnly: true }
            - { name: maps, mountPath: /maps }
      volumes:
        - name: scenario
          configMap: { name: funnelras-scenario }
        - name: maps
          persistentVolumeClaim: { claimName: funnelras-maps }
---
# Apply once the shards are complete: merge refuses a missing or repeated shard, so a merge
# that succeeds holds every cell once.
apiVersion: batch/v1
kind: Job
metadata:
  name: funnelras-map-merge
  labels: { step: merge }
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: funnelras:latest
          command: ["sh", "-c"]
          args:
            - funnelras merge /maps/paper-fig.shard-*.json -o /maps/paper-fig.map.json
          volumeMounts:
            - { name: maps, mountPath: /maps }
      volumes:
        - name: maps
          persistentVolumeClaim: { claimName: funnelras-maps }
