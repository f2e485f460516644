# The bearer token sabodem-server requires on every call but Health (statefulset.yaml reads key
# `token` of this Secret). Create it with kubectl rather than applying this file:
#
#   umask 077; openssl rand -hex 32 > sabodem-token
#   kubectl -n <namespace> create secret generic sabodem-token --from-file=token=sabodem-token
#
# Clients give the same file: sabodem --token-file sabodem-token ... (or SABODEM_TOKEN).
#
# The value below is empty on purpose: the server refuses an empty token file ("the file is
# empty") and does not start, so applying this example unchanged cannot leave a server running
# with a known token. Do not apply it over a Secret made as above: it would empty that one too.
apiVersion: v1
kind: Secret
metadata:
  name: sabodem-token
  labels:
    app.kubernetes.io/name: sabodem
type: Opaque
stringData:
  token: ""   # placeholder: a long random string (see above)
