# Kubernetes manifests for medialpartd: Secret (the auth token), Deployment,
# Service, HorizontalPodAutoscaler.  Kubernetes cannot run on the development
# machine; a test parses this file.  Set the token before applying:
#   kubectl create secret generic medialpartd-auth --from-literal=token="$(openssl rand -hex 24)"
# (or edit the Secret below); the daemon reads it from MEDIALPARTD_AUTH_TOKEN.
apiVersion: v1
kind: Secret
metadata:
  name: medialpartd-auth
type: Opaque
stringData:
  token: "replace-me-with-a-long-random-token"
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: medialpartd
  labels: {app: medialpartd}
spec:
  replicas: 3
  selector:
    matchLabels: {app: medialpartd}
  template:
    metadata:
      labels: {app: medialpartd}
    spec:
      terminationGracePeriodSeconds: 60   # SIGTERM drains (drain_timeout_ms = 30 s)
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: medialpartd
          image: medialpartd:0.1.0
          args: ["--workers", "2", "--log-format", "json"]
          env:
            - name: MEDIALPARTD_AUTH_TOKEN      # every option can come from MEDIALPARTD_<OPTION>
              valueFrom:
                secretKeyRef: {name: medialpartd-auth, key: token}
          ports:
            - {name: tcp, containerPort: 7878}
            - {name: http, containerPort: 7879}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
          resources:
            requests: {cpu: "2", memory: 256Mi}
            limits: {cpu: "2", memory: 1Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
---
apiVersion: v1
kind: Service
metadata:
  name: medialpartd
spec:
  selector: {app: medialpartd}
  ports:
    - {name: tcp, port: 7878, targetPort: tcp}
    - {name: http, port: 7879, targetPort: http}
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: medialpartd
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: medialpartd}
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
