# The merge step of k8s-bake-job.yaml: joins the 8 parts into /data/out/world.probes (byte-
# identical to a single-process bake) and writes the merged log /data/out/world.bake.json.
apiVersion: batch/v1
kind: Job
metadata:
  name: probekit-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/probekit:latest
          command: ["/bin/sh", "-c"]
          args: ["probekit merge /data/out/world.shard-*-of-8.part -o /data/out/world.probes"]
          resources:
            requests: {cpu: "1", memory: 8Gi}
          volumeMounts:
            - {name: work, mountPath: /data}
      volumes:
        - name: work
          persistentVolumeClaim: {claimName: probekit-work}
