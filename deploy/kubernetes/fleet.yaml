# radsearch as a fleet on Kubernetes (docs/fleet.md): planner replicas that share their
# searches through Redis behind haproxy, trainer workers that share one job queue in the same
# Redis, and one model store on a ReadWriteMany volume that the trainers publish into and the
# planners read. Build and push the image (deploy/container/Dockerfile), set `image:` below,
# then:
#
#   kubectl apply -f deploy/kubernetes/fleet.yaml
#
# Clients call the radsearch-planner Service (haproxy), which keeps the calls of one search on
# one planner while it is up (the radsearch-session header) and spreads searches over all;
# any planner answers any call, so a planner that goes (a crash, a scale-down, a rolling
# update) costs its searches one rebuild each and the client nothing. Every pod serves
# Prometheus metrics on port 9464 (/metrics), announced by the prometheus.io annotations.
# Redis here keeps its data in memory only: a Redis restart ends the live searches (clients
# start them again) and the queued jobs' queue entries; for more, run Redis with persistence
# or a managed Redis and point --redis at it.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: radsearch-store
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 4Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radsearch-redis
  labels:
    app: radsearch-redis
spec:
  replicas: 1
  selector:
    matchLabels:
      app: radsearch-redis
  template:
    metadata:
      labels:
        app: radsearch-redis
    spec:
      containers:
        - name: redis
          image: redis:7.0
          args: [redis-server, --save, "", --appendonly, "no", --protected-mode, "no"]
          ports:
            - name: redis
              containerPort: 6379
          readinessProbe:
            tcpSocket:
              port: 6379
            periodSeconds: 5
          resources:
            requests:
              cpu: 250m
              memory: 256Mi
---
apiVersion: v1
kind: Service
metadata:
  name: radsearch-redis
spec:
  selector:
    app: radsearch-redis
  ports:
    - name: redis
      port: 6379
      targetPort: redis
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radsearch-planner
  labels:
    app: radsearch-planner
spec:
  replicas: 2
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  selector:
    matchLabels:
      app: radsearch-planner
  template:
    metadata:
      labels:
        app: radsearch-planner
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: planner
          image: radsearch:latest
          args: [radsearch-planner, --listen, "0.0.0.0:50051", --store, /var/lib/radsearch/store,
                 --redis, "radsearch-redis:6379", --metrics-listen, "0.0.0.0:9464"]
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9464
          volumeMounts:
            - name: store
              mountPath: /var/lib/radsearch
          # SERVING once the registry holds a model (grpc.health.v1).
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 20
          # The autoscaler scales on CPU against this request. Memory: 18 MB idle with the
          # shipped models, about 3.3 MB per live bayes search on 10 x 10.
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
      volumes:
        - name: store
          persistentVolumeClaim:
            claimName: radsearch-store
---
# The planners' own addresses, for haproxy to find by DNS (no cluster IP).
apiVersion: v1
kind: Service
metadata:
  name: radsearch-planner-pods
spec:
  clusterIP: None
  selector:
    app: radsearch-planner
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: radsearch-planner
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: radsearch-planner
  minReplicas: 2
  maxReplicas: 16
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: radsearch-planner
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app: radsearch-planner
---
# haproxy in front of the planners: deploy/proxy/haproxy.cfg, with the planners found by DNS.
apiVersion: v1
kind: ConfigMap
metadata:
  name: radsearch-proxy
data:
  haproxy.cfg: |
    global
      log stderr format short local0 notice
      maxconn 4000
    resolvers cluster
      parse-resolv-conf
      hold valid 5s
    defaults
      mode http
      log global
      timeout connect 1s
      timeout client 5m
      timeout server 5m
      retries 2
      option redispatch 1
      retry-on conn-failure empty-response 0rtt-rejected
    frontend grpc
      bind :50051 proto h2
      default_backend planners
    backend planners
      balance hdr(radsearch-session)
      hash-type consistent
      default-server proto h2 check inter 300ms fall 2 rise 1 observe layer4 error-limit 1 on-error mark-down resolvers cluster init-addr none
      server-template planner 16 radsearch-planner-pods:50051
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radsearch-proxy
  labels:
    app: radsearch-proxy
spec:
  replicas: 2
  selector:
    matchLabels:
      app: radsearch-proxy
  template:
    metadata:
      labels:
        app: radsearch-proxy
    spec:
      containers:
        - name: haproxy
          image: haproxy:2.6
          ports:
            - name: grpc
              containerPort: 50051
          volumeMounts:
            - name: config
              mountPath: /usr/local/etc/haproxy
          readinessProbe:
            tcpSocket:
              port: 50051
            periodSeconds: 5
          resources:
            requests:
              cpu: 250m
              memory: 64Mi
      volumes:
        - name: config
          configMap:
            name: radsearch-proxy
---
apiVersion: v1
kind: Service
metadata:
  name: radsearch-planner
spec:
  selector:
    app: radsearch-proxy
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radsearch-trainer
  labels:
    app: radsearch-trainer
spec:
  # Workers on one job queue: each runs one job at a time; a job whose worker goes is taken
  # over from its last checkpoint (docs/fleet.md).
  replicas: 2
  selector:
    matchLabels:
      app: radsearch-trainer
  template:
    metadata:
      labels:
        app: radsearch-trainer
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
    spec:
      # A stopped worker checkpoints its running job first; give it the time.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: trainer
          image: radsearch:latest
          args: [radsearch-trainer, --listen, "0.0.0.0:50052", --store, /var/lib/radsearch/store,
                 --redis, "radsearch-redis:6379", --metrics-listen, "0.0.0.0:9464"]
          ports:
            - name: grpc
              containerPort: 50052
            - name: metrics
              containerPort: 9464
          volumeMounts:
            - name: store
              mountPath: /var/lib/radsearch
          readinessProbe:
            grpc:
              port: 50052
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50052
            initialDelaySeconds: 10
            periodSeconds: 20
          # A 6,000-episode fine-tune peaked at 48 MB (host binaries); it uses --threads cores.
          resources:
            requests:
              cpu: "2"
              memory: 128Mi
      volumes:
        - name: store
          persistentVolumeClaim:
            claimName: radsearch-store
---
apiVersion: v1
kind: Service
metadata:
  name: radsearch-trainer
spec:
  selector:
    app: radsearch-trainer
  ports:
    - name: grpc
      port: 50052
      targetPort: grpc
