# A vts sweep as a Kubernetes Indexed Job: pod i gets JOB_COMPLETION_INDEX=i and runs shard
# i of `--shards`, which must equal `completions`. Every pod writes its part into the
# shared volume at /results/shard-IIII-of-NNNN; when the Job has completed, join them:
#
#   kubectl apply -f examples/kubernetes/sweep-job.yaml
#   kubectl wait --for=condition=complete job/vts-sweep --timeout=2h
#   vts sweep merge /results --out /results/merged      # in any pod with the volume
#
# The image holds the vts binary and the sweep file with its base scenario (build one
# FROM debian:bookworm-slim with `cargo install --path .` in a builder stage).
apiVersion: batch/v1
kind: Job
metadata:
  name: vts-sweep
spec:
  completionMode: Indexed
  completions: 10
  parallelism: 10
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: vts
          image: registry.example.com/vts:latest
          command: ["vts", "sweep", "/sweeps/default.toml", "--out", "/results", "--shards", "10", "--threads", "2", "--quiet"]
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: vts-sweep-results
