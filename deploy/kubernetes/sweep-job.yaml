# A sweep as an Indexed Job: index i (0..4) runs one member of the paper's case with seed i + 1,
# in its own pod, on the CLI's in-process server (no sabodem-server needed), and writes that
# member's results folder to /results/member-i on a shared PVC.
#
# The CLI has no --seed flag (sabodem run: --out, --request-id, --on-interrupt); the seed is a
# field of the case. So the ConfigMap holds one case per index, member-<i>.json: the shipped
# cases/flume-1-40.json with "seed": i + 1, its own "name", and "numerics": {"threads": 1}
# (one thread per member; results are bitwise the same for any thread count, case.proto).
# tests/install/kubernetes/validate.js checks them against cases/flume-1-40.json.
#
#   kubectl -n <namespace> apply -f deploy/kubernetes/sweep-job.yaml
#   kubectl -n <namespace> wait --for=condition=complete job/sabodem-sweep --timeout=30m
#
# To run the members on the sabodem-server replicas instead, add to args, before "run":
#   --server sabodem-server-0.sabodem-server.<namespace>.svc:50051 --token-file <mounted token>
# (one replica by its stable name: service.yaml says why not the ClusterIP Service; the CLI does
# not check the token file's mode, so a Secret volume of sabodem-token serves as it is).
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: sabodem-sweep-cases
  labels:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: sweep
data:
  member-0.json: |
    {
      "name": "flume-1-40-seed-1",
      "seed": 1,
      "flume": {"length_m": 4.35, "width_m": 0.30, "wall_height_m": 0.50, "slope_deg": 11.4},
      "dam": {
        "upstream_face_x_m": 4.2, "height_m": 0.26, "width_m": 0.27, "depth_m": 0.09,
        "columns_per_face": 4, "beam_levels": [0.5, 1.0], "pipe_diameter_m": 0.015,
        "support": "HUNG"
      },
      "boulders": {"count": 1000, "diameter_min_m": 0.030, "diameter_max_m": 0.040,
                   "specific_gravity": 2.6, "release_distance_m": 3.5,
                   "supply_duration_s": 6.0, "initial_velocity_mps": 2.0},
      "flow": {"mean_velocity_mps": 2.0, "depth_m": 0.10, "drag_coefficient": 0.49,
               "voidage_drag": true},
      "contact": {"all": {"normal_stiffness_n_per_m": 1.0e6, "tangential_stiffness_n_per_m": 3.5e5,
                          "damping_ratio": 0.8, "tangential_damping_ratio": 0.8, "cohesion_n": 0,
                          "friction": 0.466, "rolling_friction": 0.3}},
      "numerics": {"threads": 1},
      "output": {"end_time_s": 8.0, "sample_interval_s": 0.005, "snapshot_interval_s": 0.1},
      "design": {"internal_friction_deg": 35, "unit_weight_n_m3": 15900}
    }
  member-1.json: |
    {
      "name": "flume-1-40-seed-2",
      "seed": 2,
      "flume": {"length_m": 4.35, "width_m": 0.30, "wall_height_m": 0.50, "slope_deg": 11.4},
      "dam": {
        "upstream_face_x_m": 4.2, "height_m": 0.26, "width_m": 0.27, "depth_m": 0.09,
        "columns_per_face": 4, "beam_levels": [0.5, 1.0], "pipe_diameter_m": 0.015,
        "support": "HUNG"
      },
      "boulders": {"count": 1000, "diameter_min_m": 0.030, "diameter_max_m": 0.040,
                   "specific_gravity": 2.6, "release_distance_m": 3.5,
                   "supply_duration_s": 6.0, "initial_velocity_mps": 2.0},
      "flow": {"mean_velocity_mps": 2.0, "depth_m": 0.10, "drag_coefficient": 0.49,
               "voidage_drag": true},
      "contact": {"all": {"normal_stiffness_n_per_m": 1.0e6, "tangential_stiffness_n_per_m": 3.5e5,
                          "damping_ratio": 0.8, "tangential_damping_ratio": 0.8, "cohesion_n": 0,
                          "friction": 0.466, "rolling_friction": 0.3}},
      "numerics": {"threads": 1},
      "output": {"end_time_s": 8.0, "sample_interval_s": 0.005, "snapshot_interval_s": 0.1},
      "design": {"internal_friction_deg": 35, "unit_weight_n_m3": 15900}
    }
  member-2.json: |
    {
      "name": "flume-1-40-seed-3",
      "seed": 3,
      "flume": {"length_m": 4.35, "width_m": 0.30, "wall_height_m": 0.50, "slope_deg": 11.4},
      "dam": {
        "upstream_face_x_m": 4.2, "height_m": 0.26, "width_m": 0.27, "depth_m": 0.09,
        "columns_per_face": 4, "beam_levels": [0.5, 1.0], "pipe_diameter_m": 0.015,
        "support": "HUNG"
      },
      "boulders": {"count": 1000, "diameter_min_m": 0.030, "diameter_max_m": 0.040,
                   "specific_gravity": 2.6, "release_distance_m": 3.5,
                   "supply_duration_s": 6.0, "initial_velocity_mps": 2.0},
      "flow": {"mean_velocity_mps": 2.0, "depth_m": 0.10, "drag_coefficient": 0.49,
               "voidage_drag": true},
      "contact": {"all": {"normal_stiffness_n_per_m": 1.0e6, "tangential_stiffness_n_per_m": 3.5e5,
                          "damping_ratio": 0.8, "tangential_damping_ratio": 0.8, "cohesion_n": 0,
                          "friction": 0.466, "rolling_friction": 0.3}},
      "numerics": {"threads": 1},
      "output": {"end_time_s": 8.0, "sample_interval_s": 0.005, "snapshot_interval_s": 0.1},
      "design": {"internal_friction_deg": 35, "unit_weight_n_m3": 15900}
    }
  member-3.json: |
    {
      "name": "flume-1-40-seed-4",
      "seed": 4,
      "flume": {"length_m": 4.35, "width_m": 0.30, "wall_height_m": 0.50, "slope_deg": 11.4},
      "dam": {
        "upstream_face_x_m": 4.2, "height_m": 0.26, "width_m": 0.27, "depth_m": 0.09,
        "columns_per_face": 4, "beam_levels": [0.5, 1.0], "pipe_diameter_m": 0.015,
        "support": "HUNG"
      },
      "boulders": {"count": 1000, "diameter_min_m": 0.030, "diameter_max_m": 0.040,
                   "specific_gravity": 2.6, "release_distance_m": 3.5,
                   "supply_duration_s": 6.0, "initial_velocity_mps": 2.0},
      "flow": {"mean_velocity_mps": 2.0, "depth_m": 0.10, "drag_coefficient": 0.49,
               "voidage_drag": true},
      "contact": {"all": {"normal_stiffness_n_per_m": 1.0e6, "tangential_stiffness_n_per_m": 3.5e5,
                          "damping_ratio": 0.8, "tangential_damping_ratio": 0.8, "cohesion_n": 0,
                          "friction": 0.466, "rolling_friction": 0.3}},
      "numerics": {"threads": 1},
      "output": {"end_time_s": 8.0, "sample_interval_s": 0.005, "snapshot_interval_s": 0.1},
      "design": {"internal_friction_deg": 35, "unit_weight_n_m3": 15900}
    }
  member-4.json: |
    {
      "name": "flume-1-40-seed-5",
      "seed": 5,
      "flume": {"length_m": 4.35, "width_m": 0.30, "wall_height_m": 0.50, "slope_deg": 11.4},
      "dam": {
        "upstream_face_x_m": 4.2, "height_m": 0.26, "width_m": 0.27, "depth_m": 0.09,
        "columns_per_face": 4, "beam_levels": [0.5, 1.0], "pipe_diameter_m": 0.015,
        "support": "HUNG"
      },
      "boulders": {"count": 1000, "diameter_min_m": 0.030, "diameter_max_m": 0.040,
                   "specific_gravity": 2.6, "release_distance_m": 3.5,
                   "supply_duration_s": 6.0, "initial_velocity_mps": 2.0},
      "flow": {"mean_velocity_mps": 2.0, "depth_m": 0.10, "drag_coefficient": 0.49,
               "voidage_drag": true},
      "contact": {"all": {"normal_stiffness_n_per_m": 1.0e6, "tangential_stiffness_n_per_m": 3.5e5,
                          "damping_ratio": 0.8, "tangential_damping_ratio": 0.8, "cohesion_n": 0,
                          "friction": 0.466, "rolling_friction": 0.3}},
      "numerics": {"threads": 1},
      "output": {"end_time_s": 8.0, "sample_interval_s": 0.005, "snapshot_interval_s": 0.1},
      "design": {"internal_friction_deg": 35, "unit_weight_n_m3": 15900}
    }
---
# The members' results folders. parallelism 2 puts two pods on it at once, perhaps on two nodes:
# that needs a ReadWriteMany storage class (NFS, CephFS, ...); ReadWriteOnce works only when both
# pods land on one node. About 5 MB of results a member (docs/operations.md).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: sabodem-sweep-results
  labels:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: sweep
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sabodem-sweep
  labels:
    app.kubernetes.io/name: sabodem
    app.kubernetes.io/component: sweep
spec:
  completionMode: Indexed
  completions: 5                       # indexes 0..4: member-0.json .. member-4.json
  parallelism: 2
  # A failed index is retried once, the others go on (batch/v1, Kubernetes 1.29 and later).
  backoffLimitPerIndex: 1
  podFailurePolicy:
    rules:
      # exit 2 (wrong command line) and 3 (the case has problems): a retry cannot help
      - action: FailIndex
        onExitCodes:
          containerName: member
          operator: In
          values: [2, 3]
      # a pod evicted or preempted is not the member's failure
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
            status: "True"
  template:
    metadata:
      labels:
        app.kubernetes.io/name: sabodem
        app.kubernetes.io/component: sweep
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001                 # the image's user sabodem
        runAsGroup: 10001
        fsGroup: 10001                   # the results PVC and the scratch dir writable
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: member
          image: sabodem:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["sabodem"]           # the CLI, installed beside sabodem-server in the image
          # $(JOB_COMPLETION_INDEX) is expanded by the kubelet (no shell needed) from the env
          # below. Global flags come before the subcommand.
          args:
            - --data-dir                 # the in-process server's job store: scratch
            - /var/lib/sabodem
            - --plain
            - run
            - /cases/member-$(JOB_COMPLETION_INDEX).json
            - --out
            - /results/member-$(JOB_COMPLETION_INDEX)
          env:
            # the Job controller sets this too; declared here so that the expansion above does
            # not depend on it
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          resources:
            # one thread ("numerics": {"threads": 1}); the paper's case peaked at 43 MB on 2 cores
            # (README), so 256Mi requested, 1Gi as the limit. One member on one thread took
            # 51-103 s in the validation test (docs/benchmarks.md).
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: cases
              mountPath: /cases
              readOnly: true
            - name: scratch
              mountPath: /var/lib/sabodem
            - name: results
              mountPath: /results
      volumes:
        - name: cases
          configMap:
            name: sabodem-sweep-cases
        - name: scratch
          emptyDir:
            sizeLimit: 1Gi
        - name: results
          persistentVolumeClaim:
            claimName: sabodem-sweep-results
