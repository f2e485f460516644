# Two Services for the StatefulSet sabodem-server (statefulset.yaml).
#
# Each replica has its own job store, and a job id means something only on the replica that
# stored it (ids are "job-<ms>-<counter>" per process: two replicas can even hand out the same
# one). So a client that will come back to a job (status, watch, fetch, resume, delete) submits
# it to one replica by that replica's stable name and keeps the name with the job id:
#
#   sabodem --server sabodem-server-1.sabodem-server.<namespace>.svc:50051 --token-file T submit case.json
#   sabodem --server sabodem-server-1.sabodem-server.<namespace>.svc:50051 --token-file T status <job id>
#
# The server does not say which replica answered, so the ClusterIP Service sabodem-submit is for
# calls that need no later call on the same replica: `sabodem validate`, and `sabodem run`
# (submit, watch and fetch over one connection: kube-proxy balances connections, not calls; if
# that connection breaks, the reconnect may land on another replica, which does not know the job).
---
# Headless: governs the StatefulSet (spec.serviceName) and gives each ready replica the DNS name
# sabodem-server-N.sabodem-server.<namespace>.svc. Also the per-pod target for Prometheus (9464).
apiVersion: v1
kind: Service
metadata:
  name: sabodem-server
  labels:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: server
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c     # gRPC without TLS in the cluster
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
      appProtocol: http
---
# ClusterIP: one address in front of all ready replicas, for new work that needs no later call
# on the same replica (see the top of this file).
apiVersion: v1
kind: Service
metadata:
  name: sabodem-submit
  labels:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: server
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
