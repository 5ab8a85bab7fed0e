# A campaign on Kubernetes: an Indexed Job with one `rapier-plant sweep --shard K/N` per index
# (K = JOB_COMPLETION_INDEX + 1), shards on a shared volume, then a second Job that merges them.
# The image is built by cluster/Dockerfile:
#
#   docker build -f cluster/Dockerfile -t ftsta-campaign:0.1.0 .   # push it where the cluster pulls
#   kubectl apply -f cluster/campaign-job.yaml                     # the shards
#   kubectl wait --for=condition=complete --timeout=24h job/monte-carlo-shards
#   kubectl apply -f cluster/campaign-merge.yaml                   # the merge
#
# The shard count N appears twice below (completions and --shard): change both together.
# A lost pod is retried for its own index (backoffLimitPerIndex, Kubernetes >= 1.29); a shard
# folder whose rows do not match the row count and checksum of its campaign.json is refused by
# the merge, naming the shard, and its index can be run again alone.
#
# The volume needs ReadWriteMany (NFS, CephFS, …): every pod writes its own folder in it.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: campaign
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 2Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: monte-carlo-shards
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  maxFailedIndexes: 4
  template:
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 65534
      containers:
      - name: sweep
        image: ftsta-campaign:0.1.0
        resources:
          requests: { cpu: "4", memory: 256Mi }
          limits: { cpu: "4", memory: 512Mi }
        env:
        - name: THREADS
          valueFrom:
            resourceFieldRef: { resource: limits.cpu }
        command: ["sh", "-c"]
        args:
        - >-
          K=$((JOB_COMPLETION_INDEX + 1)) &&
          exec rapier-plant sweep campaigns/monte-carlo.toml --shard "$K/16" --threads "$THREADS"
          --out "/shared/monte-carlo/shards/$K-of-16"
        volumeMounts: [{ name: shared, mountPath: /shared }]
      volumes:
      - name: shared
        persistentVolumeClaim: { claimName: campaign }
