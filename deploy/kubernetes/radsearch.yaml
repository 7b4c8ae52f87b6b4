# radsearch on Kubernetes: one pod with the planner and the trainer on one model store (a
# persistent volume), so that the planner picks up the versions the trainer publishes, and a
# Service for each. Build the image first (deploy/container/Dockerfile) and push it where the
# cluster pulls from; set `image:` below to it. Then:
#
#   kubectl apply -f deploy/kubernetes/radsearch.yaml
#
# One replica only, replaced by Recreate: the trainer journals its jobs in the store, and two
# trainers on one store would run the same jobs. The planner keeps its sessions in memory; a
# client resumes a search after a restart (see the README). Both servers listen in
# plaintext here; for a network you do not trust, mount a Secret with a certificate and add
# --tls-cert / --tls-key (see TLS in the README).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: radsearch-store
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radsearch
  labels:
    app: radsearch
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app: radsearch
  template:
    metadata:
      labels:
        app: radsearch
    spec:
      # The trainer checkpoints its running job when stopped; give it the time.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: planner
          image: radsearch:latest
          args: [radsearch-planner, --listen, "0.0.0.0:50051", --store, /var/lib/radsearch/store]
          ports:
            - name: planner
              containerPort: 50051
          volumeMounts:
            - name: store
              mountPath: /var/lib/radsearch
          # The planner reports SERVING once its registry holds a model.
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 20
          # Measured on the host binaries: 18 MB idle with the shipped models, 228 MB at the peak
          # of 64 concurrent bayes searches (about 3.3 MB each; --max-large-sessions caps them
          # at 256 by default, about 0.9 GB). Set a limit to suit the searches you expect.
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
        - name: trainer
          image: radsearch:latest
          args: [radsearch-trainer, --listen, "0.0.0.0:50052", --store, /var/lib/radsearch/store]
          ports:
            - name: trainer
              containerPort: 50052
          volumeMounts:
            - name: store
              mountPath: /var/lib/radsearch
          readinessProbe:
            grpc:
              port: 50052
            periodSeconds: 5
          # A 6,000-episode fine-tune peaked at 48 MB (host binaries).
          resources:
            requests:
              cpu: "1"
              memory: 128Mi
      volumes:
        - name: store
          persistentVolumeClaim:
            claimName: radsearch-store
---
apiVersion: v1
kind: Service
metadata:
  name: radsearch-planner
spec:
  selector:
    app: radsearch
  ports:
    - name: grpc
      port: 50051
      targetPort: planner
---
apiVersion: v1
kind: Service
metadata:
  name: radsearch-trainer
spec:
  selector:
    app: radsearch
  ports:
    - name: grpc
      port: 50052
      targetPort: trainer
