# A recovery study as a Kubernetes Indexed Job: pod i (JOB_COMPLETION_INDEX, 0-based) runs
# shard i+1 of N into /results/shard-i on a shared volume; the Job in k8s-merge.yaml then merges them into
# exactly what one unsharded `dynasim sweep` writes.
#
#   kubectl create configmap dynasim-study --from-file=study.toml=assets/studies/recovery-matrix.toml
#   kubectl apply -f assets/studies/k8s-sweep.yaml
#   kubectl wait --for=condition=complete job/dynasim-sweep --timeout=1h
#   kubectl apply -f assets/studies/k8s-merge.yaml
#
# The image is any with the dynasim binary on its PATH (build it with `cargo build --release`
# and copy target/release/dynasim into a slim Debian image). N appears twice below
# (completions and SHARDS): keep them equal.
apiVersion: batch/v1
kind: Job
metadata:
  name: dynasim-sweep
spec:
  completions: 8
  parallelism: 8
  completionMode: Indexed
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: dynasim:latest
          env:
            - name: SHARDS
              value: "8"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              dynasim sweep /study/study.toml
              --shard "$((JOB_COMPLETION_INDEX + 1))/$SHARDS"
              --out "/results/shard-$JOB_COMPLETION_INDEX"
              --threads 1
          resources:
            requests: { cpu: "1", memory: 256Mi }
            limits: { cpu: "1", memory: 512Mi }
          volumeMounts:
            - { name: study, mountPath: /study }
            - { name: results, mountPath: /results }
      volumes:
        - name: study
          configMap: { name: dynasim-study }
        - name: results
          persistentVolumeClaim: { claimName: dynasim-results }
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: dynasim-results
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests: { storage: 1Gi }
