# A glint sweep as a Kubernetes Indexed Job: pod k of 8 runs shard k of
# `glint sweep --config q12 --widths 8..=12` into /out/shard<k> on a shared volume; then
# `glint merge /out/shard0 ... /out/shard7 --out /out/merged`. The Job controller gives each
# pod its index in JOB_COMPLETION_INDEX (and the batch.kubernetes.io/job-completion-index
# annotation) but not the number of indexes: that has to be written into the manifest.
# Checked by tests/cluster/k8s-validate.py (tests/k8s.rs); never run on a real cluster.
apiVersion: batch/v1
kind: Job
metadata:
  name: glint-sweep-q12
  labels:
    app.kubernetes.io/name: glint
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 2
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: glint
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: glint:0.1.0
          command: ["glint"]
          # $(JOB_COMPLETION_INDEX) is expanded by the kubelet from the container's
          # environment, where the Job controller puts it.
          args:
            - sweep
            - --config
            - q12
            - --widths
            - 8..=12
            - --shard
            - auto
            - --out
            - /out/shard$(JOB_COMPLETION_INDEX)
            - --quiet
          env:
            # The number of shards, for --shard auto: the Job controller does not pass it.
            - name: GLINT_SHARD_COUNT
              value: "8"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: glint-sweep-out
