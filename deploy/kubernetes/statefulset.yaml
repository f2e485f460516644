# sabodem-server as a StatefulSet: each replica is a server of its own with its own job store on
# its own PersistentVolumeClaim (data-sabodem-server-N), reachable as
# sabodem-server-N.sabodem-server.<namespace>.svc:50051 through the headless Service of
# service.yaml. Replicas share nothing: a job lives on the replica it was submitted to
# (README.md, "Reaching a job").
#
# Security: gRPC on 50051 is plaintext in the pod (--insecure) and needs the bearer token from the
# Secret sabodem-token (secret.example.yaml). TLS is expected in front of the pods: at the
# ingress / gateway (backend protocol h2c) or from a service mesh's mTLS. Not --tls-cert/--tls-key,
# because the server has one port for the API and the health service, and the kubelet's built-in
# gRPC probe (below) connects without TLS. --insecure only lifts the server's "non-loopback needs
# TLS and a token" rule; the token is still required on every call but Health.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: sabodem-server
  labels:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: server
    app.kubernetes.io/version: "0.1.0"
spec:
  serviceName: sabodem-server          # the headless Service: stable per-replica DNS names
  replicas: 2
  podManagementPolicy: Parallel        # replicas are independent; no start order needed
  updateStrategy:
    type: RollingUpdate
  persistentVolumeClaimRetentionPolicy:
    whenDeleted: Retain                # deleting the StatefulSet keeps the job stores
    whenScaled: Retain                 # scaling down keeps data-sabodem-server-N for a scale-up
  selector:
    matchLabels:
      app.kubernetes.io/name: sabodem
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: sabodem
        app.kubernetes.io/component: server
    spec:
      # SIGTERM: each running job stops at its next step, is checkpointed and stored as
      # INTERRUPTED; the next start resumes it (docs/operations.md: a step and a checkpoint take
      # 13 ms for the paper's case). 60 s as in the systemd unit's TimeoutStopSec.
      terminationGracePeriodSeconds: 60
      automountServiceAccountToken: false   # the server never talks to the Kubernetes API
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001                 # the image's user sabodem
        runAsGroup: 10001
        fsGroup: 10001                   # makes the PVC writable by the server
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      initContainers:
        # The server refuses a token file that its group or others may read (mode & 0077), and
        # with fsGroup set the kubelet makes every file of a Secret volume group-readable (0440,
        # whatever defaultMode says: kubernetes/kubernetes#57923). So the token is copied, mode
        # 0600 and owned by 10001, onto a memory-backed emptyDir that the server reads.
        # Needs /bin/sh and cat in the image (a Debian base has both). A rotated token reaches
        # the server at its next start: kubectl rollout restart statefulset/sabodem-server.
        - name: token
          image: sabodem:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c", "umask 077 && cat /run/sabodem-secret/token > /etc/sabodem/token"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          resources:
            requests:
              cpu: 10m
              memory: 16Mi
            limits:
              cpu: 100m
              memory: 64Mi
          volumeMounts:
            - name: token-secret
              mountPath: /run/sabodem-secret
              readOnly: true
            - name: token
              mountPath: /etc/sabodem
      containers:
        - name: server
          image: sabodem:0.1.0             # deploy/container/Containerfile; entrypoint sabodem-server
          imagePullPolicy: IfNotPresent
          args:
            - --listen
            - 0.0.0.0:50051
            - --data-dir
            - /var/lib/sabodem
            - --workers
            - "1"
            - --cores                      # --workers jobs at once, each on cores / workers threads
            - "2"                          # = the cpu request and limit below
            - --token-file
            - /etc/sabodem/token
            - --insecure                   # TLS in front of the pod: see the top of this file
            - --metrics-listen             # Prometheus text, GET /metrics (no token)
            - 0.0.0.0:9464
            - --max-memory-bytes           # the engine's estimate per job, checked at submission:
            - "3221225472"                 # 3 GiB, so a case too big for the 4Gi limit is refused
                                           # instead of OOM-killed (default 8 GiB)
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          resources:
            # cpu: the job's threads (--cores 2, one worker) and nothing more; request = limit so
            # the scheduler reserves what the engine will use.
            # memory: the paper's case peaks at 43 MB (README: sabodem run on 2 cores,
            # /usr/bin/time -v), so 1Gi requested leaves room for larger cases and the gRPC
            # streams; the 4Gi limit sits above --max-memory-bytes (3 GiB) for the server's own
            # memory besides the engine's.
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true     # the server writes only /var/lib/sabodem
            capabilities:
              drop: ["ALL"]
          # Native gRPC probes on grpc.health.v1.Health (the overall status, service ""), which
          # the server answers without a token; it turns NOT_SERVING when it begins to stop.
          # startupProbe: a start reads the job store (cuts a log's torn tail, takes a running
          # job's counts from its logs); it is given up to 60 x 5 s before liveness takes over.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 5
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          # livenessProbe: lenient (a restart after 6 x 20 s unanswered), because while a job runs
          # its threads take the whole cpu limit and the health call shares it.
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 20
            timeoutSeconds: 10
            failureThreshold: 6
          volumeMounts:
            - name: data
              mountPath: /var/lib/sabodem
            - name: token
              mountPath: /etc/sabodem
              readOnly: true
      volumes:
        - name: token-secret
          secret:
            secretName: sabodem-token
            defaultMode: 256                 # 0400 (decimal here: YAML 1.1 and 1.2 read 0400 apart)
            items:
              - key: token
                path: token
        - name: token
          emptyDir:
            medium: Memory
            sizeLimit: 1Mi
  volumeClaimTemplates:
    # One per replica: data-sabodem-server-0, data-sabodem-server-1, ... The paper's case leaves
    # about 10 MB a job (docs/operations.md: 5.2 MB of logs, the results about as large again);
    # bound the store with --keep-jobs / --keep-days.
    - metadata:
        name: data
        labels:
          app.kubernetes.io/name: sabodem
          app.kubernetes.io/component: server
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 10Gi
