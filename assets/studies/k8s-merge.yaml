# Merges the shards the Indexed Job in k8s-sweep.yaml wrote into /results/merged: exactly what
# one unsharded `dynasim sweep` writes. Apply it once that Job is complete.
apiVersion: batch/v1
kind: Job
metadata:
  name: dynasim-sweep-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: dynasim:latest
          command: ["/bin/sh", "-c"]
          args: ["dynasim sweep merge /results/shard-* --out /results/merged"]
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: dynasim-results }
