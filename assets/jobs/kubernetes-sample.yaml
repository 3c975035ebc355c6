# A study as a Kubernetes Indexed Job: pod k of N runs `cannula sample --shard k/N` and writes
# its shard to a shared volume (the shards together are exactly the rows of the whole study).
# Build an image holding the `cannula` binary (cargo build --release; target/release/cannula),
# name it below, then: kubectl apply -f assets/jobs/kubernetes-sample.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: cannula-study
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sample
          image: registry.example.org/cannula:0.1.0   # your image with /usr/local/bin/cannula
          command: ["/bin/sh", "-c"]
          args:
            - >-
              cannula sample three-tube --count 10000000 --beta-span-mm 10 --seed 7
              --shard "$JOB_COMPLETION_INDEX/16"
              -o "/study/three-tube-$JOB_COMPLETION_INDEX-of-16.parquet"
          env:
            - name: RAYON_NUM_THREADS
              value: "4"
          resources:
            requests: { cpu: "4", memory: "1Gi" }
            limits: { cpu: "4", memory: "2Gi" }
          volumeMounts:
            - { name: study, mountPath: /study }
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: cannula-study   # a ReadWriteMany claim shared by the pods
