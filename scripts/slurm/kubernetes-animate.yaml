# A growth animation as a Kubernetes Indexed Job: each pod draws the frames of
# STEPS_PER_POD derivation steps from JOB_COMPLETION_INDEX × STEPS_PER_POD + 1, as the
# Slurm array of animate.sbatch does. `sprig animate` frames are deterministic, so any
# pod may be retried. Not run in sprig's tests (no cluster here); the Slurm scripts are.
#
#   kubectl apply -f scripts/slurm/kubernetes-animate.yaml
#
# Edit the image (one with the sprig binary and the model), the model path, the volume
# the frames go to, and completions × STEPS_PER_POD ≥ the frames wanted.
apiVersion: batch/v1
kind: Job
metadata:
  name: sprig-animate
spec:
  completionMode: Indexed
  completions: 12
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sprig
          image: registry.example.org/sprig:latest
          env:
            - name: STEPS_PER_POD
              value: "10"
            - name: RAYON_NUM_THREADS
              value: "4"
          resources:
            requests: { cpu: "4", memory: 4Gi }
          command: ["/bin/sh", "-c"]
          args:
            - >-
              first=$((JOB_COMPLETION_INDEX * STEPS_PER_POD + 1));
              last=$((first + STEPS_PER_POD - 1));
              exec sprig animate /models/plant -o /frames/frame%04d.png
              --engine render --size 1920x1080 --spp 256 --frames "$first..$last"
          volumeMounts:
            - { name: models, mountPath: /models, readOnly: true }
            - { name: frames, mountPath: /frames }
      volumes:
        - name: models
          persistentVolumeClaim: { claimName: sprig-models }
        - name: frames
          persistentVolumeClaim: { claimName: sprig-frames }
