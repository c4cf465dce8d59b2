# One frame rendered by pathcuts as a Kubernetes Indexed Job: pod k renders
# part k of PARTS (its JOB_COMPLETION_INDEX) into the shared volume, and a
# second Job merges the parts once all PARTS files are there. Parts are
# written to a temporary file and renamed, so a part file that exists is
# complete; a pod that dies is retried for its own index only.
#
# Set the image, the scene and PARTS (= completions) before applying:
#   kubectl apply -f deploy/kubernetes/pathcuts.yaml
# The frame is /frames/frame.exr on the volume. See deploy/README.md.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: pathcuts-frames
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: pathcuts-parts
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: part
          image: registry.example.com/pathcuts:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec pathcuts render "$SCENE" --part "$JOB_COMPLETION_INDEX/$PARTS"
              --exr "$OUT/part_$JOB_COMPLETION_INDEX.exr"
          env:
            - name: PARTS
              value: "16"
            - name: SCENE
              value: /scenes/scene.xml
            - name: OUT
              value: /frames
          resources:
            requests:
              cpu: "16"
              memory: 32Gi
          volumeMounts:
            - name: frames
              mountPath: /frames
            - name: scenes
              mountPath: /scenes
              readOnly: true
      volumes:
        - name: frames
          persistentVolumeClaim:
            claimName: pathcuts-frames
        - name: scenes
          configMap:
            name: pathcuts-scene
---
apiVersion: batch/v1
kind: Job
metadata:
  name: pathcuts-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      initContainers:
        - name: wait-for-parts
          image: registry.example.com/pathcuts:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              until [ "$(ls "$OUT"/part_*.exr 2>/dev/null | wc -l)" -ge "$PARTS" ];
              do sleep 10; done
          env:
            - name: PARTS
              value: "16"
            - name: OUT
              value: /frames
          volumeMounts:
            - name: frames
              mountPath: /frames
      containers:
        - name: merge
          image: registry.example.com/pathcuts:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec pathcuts merge "$OUT"/part_*.exr --exr "$OUT/frame.exr"
          env:
            - name: OUT
              value: /frames
          volumeMounts:
            - name: frames
              mountPath: /frames
      volumes:
        - name: frames
          persistentVolumeClaim:
            claimName: pathcuts-frames
