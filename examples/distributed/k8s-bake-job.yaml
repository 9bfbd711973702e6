# A distributed probekit bake as a Kubernetes Indexed Job: completions = parallelism = N shards,
# JOB_COMPLETION_INDEX (0..N-1) is the shard index I. The scene and the outputs live on a
# ReadWriteMany volume (NFS, CephFS, EFS, Filestore); with an object store instead, an init
# container downloads the scene and a final step uploads /data/out (see docs/distributed.md).
# kubectl apply -f k8s-bake-job.yaml; kubectl wait --for=condition=complete job/probekit-bake;
# then kubectl apply -f k8s-merge-job.yaml.
# A failed pod is retried for its own index only (backoffLimitPerIndex): the other shards'
# parts are kept. To rerun one shard by hand, run the same command with JOB_COMPLETION_INDEX set.
apiVersion: batch/v1
kind: Job
metadata:
  name: probekit-bake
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
          image: registry.example.com/probekit:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              probekit bake /data/in/track.glb -o /data/out/world.probes
              --seed 1 --threads 0 --progress lines
              --shard "${JOB_COMPLETION_INDEX}/8"
          resources:
            requests: {cpu: "16", memory: 16Gi}
            limits: {memory: 16Gi}
          volumeMounts:
            - {name: work, mountPath: /data}
      volumes:
        - name: work
          persistentVolumeClaim: {claimName: probekit-work}
