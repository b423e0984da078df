# Glint's pods: stateless, CPU-bound, two threads of compute each (the pools
# size themselves to the CPU limit). Probes, shutdown timing and resources are
# explained in README.md, "Container and Kubernetes".
apiVersion: apps/v1
kind: Deployment
metadata:
  name: glint
  labels:
    app.kubernetes.io/name: glint
    app.kubernetes.io/component: server
spec:
  # The HorizontalPodAutoscaler (hpa.yaml) owns the count from here on.
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: glint
      app.kubernetes.io/component: server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      # A new pod is ready before an old one goes: capacity never drops.
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: glint
        app.kubernetes.io/component: server
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # The service calls no Kubernetes API and needs no service links.
      automountServiceAccountToken: false
      enableServiceLinks: false
      # preStop (5 s) + GLINT_SHUTDOWN_GRACE (25 s) + 5 s to exit; past this
      # the kubelet sends SIGKILL.
      terminationGracePeriodSeconds: 35
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: glint
              app.kubernetes.io/component: server
      containers:
        - name: glint
          image: glint:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["serve"]
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: GLINT_BIND
              value: "0.0.0.0:8080"
            - name: GLINT_SHUTDOWN_GRACE
              value: "25"
            - name: GLINT_LOG_FORMAT
              value: json
            - name: RUST_LOG
              value: info
            # Evaluations one thread does a second on the slowest path: a
            # request's work limit is this x the pod's threads x 60 s (413
            # beyond it). 1e7 fits the release build on the development
            # machine; lower it for slower nodes so that what is admitted
            # finishes within the time limit.
            - name: GLINT_WORK_PER_THREAD_SECOND
              value: "1e7"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          # Liveness waits until the server first listens (up to 30 s, e.g.
          # while a large --data directory is validated).
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          # Restart only a server that stops answering: /healthz is answered
          # off the compute pool, so a busy pod still passes.
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          # Traffic only while ready: 503 while starting and while draining.
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          lifecycle:
            # Let the endpoint removal reach every proxy before SIGTERM; the
            # image has no shell, hence the kubelet's sleep (Kubernetes 1.30+).
            preStop:
              sleep:
                seconds: 5
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            runAsUser: 65532
            runAsGroup: 65532
            capabilities:
              drop: ["ALL"]
            seccompProfile:
              type: RuntimeDefault
