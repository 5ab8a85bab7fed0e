# The merge after cluster/campaign-job.yaml has completed: every shard folder joined into
# /shared/monte-carlo (runs.csv, campaign.json, envelope.md). It refuses missing, duplicated,
# incomplete or mixed-campaign shards and names them; the Job then fails and its log says which.
apiVersion: batch/v1
kind: Job
metadata:
  name: monte-carlo-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 65534
      containers:
      - name: merge
        image: ftsta-campaign:0.1.0
        command: ["sh", "-c"]
        args:
        - >-
          exec rapier-plant merge $(for k in $(seq 1 16); do echo /shared/monte-carlo/shards/$k-of-16; done)
          --out /shared/monte-carlo
        volumeMounts: [{ name: shared, mountPath: /shared }]
      volumes:
      - name: shared
        persistentVolumeClaim: { claimName: campaign }
