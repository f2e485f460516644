#!/usr/bin/env node
// Broken copies of deploy/kubernetes for kubernetes_test.sh: each one a directory under OUT_DIR
// with every manifest, one of them changed in one way that validate.js must reject.
//
//   node mutants.js MANIFEST_DIR OUT_DIR
//
// Writes OUT_DIR/<name>/*.yaml and OUT_DIR/mutants.tsv: name, the text validate.js's output must
// contain, and text it must not contain ("-": nothing). The first entry, "roundtrip", is the
// manifests written back by js-yaml unchanged: it must pass, so that the others fail for their
// change and not for the rewriting. A change that does not find what it changes throws.
"use strict";

const fs = require("fs");
const path = require("path");
const yaml = require("js-yaml");

const [src, out] = process.argv.slice(2);
if (!src || !out) {
  console.error("usage: node mutants.js MANIFEST_DIR OUT_DIR");
  process.exit(2);
}
const files = fs.readdirSync(src).filter((f) => /\.ya?ml$/.test(f)).sort();
const texts = Object.fromEntries(files.map((f) => [f, fs.readFileSync(path.join(src, f), "utf8")]));

function find(docs, kind, name) {
  const d = docs.find((x) => x && x.kind === kind && (!name || (x.metadata && x.metadata.name === name)));
  if (!d) throw new Error(`mutants.js: no ${kind} ${name || ""} to change`);
  return d;
}
function need(v, what) {
  if (v === undefined) throw new Error(`mutants.js: ${what} not found`);
  return v;
}
const server = (docs) => need(find(docs, "StatefulSet").spec.template.spec.containers.find((c) => c.name === "server"), "container server");
const member = (docs) => need(find(docs, "Job").spec.template.spec.containers[0], "Job container");
function rename(o, from, to) {
  need(o[from], from);
  o[to] = o[from];
  delete o[from];
}
function replaceArg(c, from, to) {
  const i = c.args.indexOf(from);
  if (i < 0) throw new Error(`mutants.js: arg ${from} not found`);
  c.args[i] = to;
}

// name, file, change (docs => void, or {text: [from, to]}), must contain, must not contain
const mutants = [
  ["roundtrip", null, null, ": ok: ", "-"],
  // the four the brief names
  ["pod-template-misspelt-field", "statefulset.yaml", (d) => rename(server(d).securityContext, "readOnlyRootFilesystem", "readOnlyRootFilesytem"),
    "[fields] spec.template.spec.containers[0].securityContext.readOnlyRootFilesytem: Object literal may only specify known properties", "[schema]"],
  ["container-port-wrong-type", "statefulset.yaml", (d) => { need(server(d).ports[0].containerPort, "port"); server(d).ports[0].containerPort = "x"; },
    "[schema] spec.template.spec.containers[0].ports[0].containerPort: must be integer", "-"],
  ["statefulset-without-selector", "statefulset.yaml", (d) => { const s = find(d, "StatefulSet").spec; need(s.selector, "selector"); delete s.selector; },
    "[schema] spec: must have required property selector", "-"],
  ["service-selector-matches-nothing", "service.yaml", (d) => { const s = find(d, "Service", "sabodem-submit").spec.selector; need(s["app.kubernetes.io/component"], "label"); s["app.kubernetes.io/component"] = "serverx"; },
    "Service/sabodem-submit: [refs] spec.selector: {\"app.kubernetes.io/name\":\"sabodem\",\"app.kubernetes.io/component\":\"serverx\"} selects no pods", "-"],
  // more of each stage
  ["service-misspelt-field", "service.yaml", (d) => rename(find(d, "Service", "sabodem-submit").spec, "ports", "porst"),
    "[fields] spec.porst: Object literal may only specify known properties", "[schema]"],
  ["job-env-misspelt-field", "sweep-job.yaml", (d) => rename(need(member(d).env[0].valueFrom.fieldRef, "fieldRef"), "fieldPath", "fieldPth"),
    "[fields] spec.template.spec.containers[0].env[0].valueFrom.fieldRef.fieldPth: Object literal may only specify known properties", "-"],
  ["probe-misspelt-field", "statefulset.yaml", (d) => rename(server(d).livenessProbe, "periodSeconds", "periodSecond"),
    "[fields] spec.template.spec.containers[0].livenessProbe.periodSecond: Object literal may only specify known properties", "[schema]"],
  ["unknown-kind", "statefulset.yaml", (d) => { find(d, "StatefulSet").kind = "StatefullSet"; },
    "[kind] unknown apiVersion/kind \"apps/v1\" \"StatefullSet\"", "-"],
  ["unknown-api-version", "service.yaml", (d) => { find(d, "Service", "sabodem-submit").apiVersion = "core/v1"; },
    "[kind] unknown apiVersion/kind \"core/v1\" \"Service\"", "-"],
  ["document-without-name", "secret.example.yaml", (d) => { need(find(d, "Secret").metadata.name, "name"); delete find(d, "Secret").metadata.name; },
    "[meta] metadata.name: missing", "-"],
  ["yaml11-octal-mode", "statefulset.yaml", { text: ["defaultMode: 256 ", "defaultMode: 0400 "] },
    "[yaml] spec.template.spec.volumes[0].secret.defaultMode: plain scalar 0400 reads as another value", "-"],
  ["probe-port-not-a-container-port", "statefulset.yaml", (d) => { need(server(d).readinessProbe.grpc.port, "port"); server(d).readinessProbe.grpc.port = 50052; },
    "[refs] spec.template.spec.containers[0].readinessProbe.grpc.port: 50052 is not a port of container server", "-"],
  ["service-target-port-unknown", "service.yaml", (d) => { const p = find(d, "Service", "sabodem-server").spec.ports[1]; need(p.targetPort, "targetPort"); p.targetPort = "metric"; },
    "[refs] spec.ports[1].targetPort: \"metric\" is not a container port of StatefulSet/sabodem-server", "-"],
  ["secret-not-defined", "statefulset.yaml", (d) => { const v = find(d, "StatefulSet").spec.template.spec.volumes.find((x) => x.secret); need(v, "secret volume").secret.secretName = "sabodem-tokn"; },
    "[refs] spec.template.spec.volumes[0]: Secret \"sabodem-tokn\" is not defined in these files", "-"],
  ["secret-key-missing", "secret.example.yaml", (d) => rename(find(d, "Secret").stringData, "token", "tokn"),
    "Secret sabodem-token has no key \"token\"", "-"],
  ["service-name-not-headless", "statefulset.yaml", (d) => { find(d, "StatefulSet").spec.serviceName = "sabodem-submit"; },
    "[refs] spec.serviceName: Service sabodem-submit is not headless", "-"],
  ["volume-mount-unknown", "statefulset.yaml", (d) => { need(server(d).volumeMounts[0], "mount").name = "dta"; },
    "[refs] spec.template.spec.containers[0].volumeMounts[0].name: \"dta\" names no volume", "-"],
  ["sweep-index-without-case", "sweep-job.yaml", (d) => { const data = find(d, "ConfigMap").data; need(data["member-4.json"], "member-4.json"); delete data["member-4.json"]; },
    "index 4 reads /cases/member-4.json, but ConfigMap sabodem-sweep-cases has no such file", "-"],
  ["sweep-undeclared-variable", "sweep-job.yaml", (d) => { const c = member(d); need(c.env, "env"); delete c.env; },
    "$(JOB_COMPLETION_INDEX) in command/args names no env var of the container", "-"],
  // project checks against the source tree
  ["server-flag-unknown", "statefulset.yaml", (d) => replaceArg(server(d), "--metrics-listen", "--metrics-listn"),
    "[project] spec.template.spec.containers[0].args: --metrics-listn is not a flag of sabodem-server", "-"],
  ["cli-flag-unknown", "sweep-job.yaml", (d) => replaceArg(member(d), "--out", "--seed"),
    "--seed is not a flag of sabodem (client/main.cc)", "-"],
  ["resource-name-misspelt", "statefulset.yaml", (d) => rename(server(d).resources.limits, "memory", "memroy"),
    "[refs] spec.template.spec.containers[0].resources.limits.memroy: not a resource name", "-"],
  ["cpu-limit-not-cores", "statefulset.yaml", (d) => { need(server(d).resources.limits.cpu, "cpu"); server(d).resources.limits.cpu = "4"; },
    "cpu request 2 and limit 4 must both equal --cores 2", "-"],
  ["data-dir-read-only", "statefulset.yaml", (d) => { need(server(d).volumeMounts.find((m) => m.name === "data"), "data mount").readOnly = true; },
    "--data-dir /var/lib/sabodem is on a read-only mount", "-"],
  ["token-file-on-secret-volume", "statefulset.yaml", (d) => { need(server(d).volumeMounts.find((m) => m.name === "token"), "token mount").name = "token-secret"; },
    "--token-file /etc/sabodem/token is a file of volume token-secret, which with fsGroup the kubelet makes group-readable", "-"],
  ["sweep-case-drifted", "sweep-job.yaml", (d) => {
    const data = find(d, "ConfigMap").data;
    const c = JSON.parse(need(data["member-2.json"], "member-2.json"));
    c.boulders.count = 999;
    data["member-2.json"] = JSON.stringify(c, null, 2) + "\n";
  }, "[project] data.member-2.json: is no shipped case", "-"],
  ["sweep-seed-twice", "sweep-job.yaml", (d) => {
    const data = find(d, "ConfigMap").data;
    const c = JSON.parse(need(data["member-3.json"], "member-3.json"));
    c.seed = 1;
    data["member-3.json"] = JSON.stringify(c, null, 2) + "\n";
  }, "[project] data.member-3.json: seed 1 is also member-0.json's", "-"],
  ["sweep-threads-unset", "sweep-job.yaml", (d) => {
    const data = find(d, "ConfigMap").data;
    const c = JSON.parse(need(data["member-0.json"], "member-0.json"));
    need(c.numerics, "numerics");
    delete c.numerics;
    data["member-0.json"] = JSON.stringify(c, null, 2) + "\n";
  }, "[project] data.member-0.json: give numerics.threads", "-"],
];

// And an unknown field in each object of each document, one at a time: the [fields] check must
// name it at its path. Maps, whose keys are free, are left out: labels, annotations, the data of
// Secrets and ConfigMaps, matchLabels, a Service's selector, resource requests and limits.
const MAPS = new Set(["labels", "annotations", "data", "stringData", "binaryData", "matchLabels", "requests",
  "limits", "nodeSelector"]);
for (const f of files) {
  const docs = yaml.loadAll(texts[f]).filter((x) => x !== null);
  docs.forEach((d, di) => {
    const objects = [];
    (function walk(v, where, key) {
      if (Array.isArray(v)) v.forEach((x, i) => walk(x, `${where}[${i}]`, null));
      else if (v && typeof v === "object") {
        const isMap = MAPS.has(key) || (d.kind === "Service" && where === "spec.selector");
        if (!isMap) objects.push(where);
        for (const [k, x] of Object.entries(v)) walk(x, where ? `${where}.${k}` : k, k);
      }
    })(d, "", null);
    objects.forEach((where, n) => {
      mutants.push([`unknown-field-${path.basename(f, ".yaml")}-${di}-${n}`, f, (all) => {
        let o = all[di];
        for (const part of where ? where.match(/[^.[\]]+/g) : []) o = o[/^[0-9]+$/.test(part) ? Number(part) : part];
        need(o, where).zzUnknownField = 1;
      }, `[fields] ${where ? where + "." : ""}zzUnknownField: Object literal may only specify known properties`, "-"]);
    });
  });
}

const dump = (docs) => docs.map((d) => yaml.dump(d, { noRefs: true, lineWidth: -1 })).join("---\n");
fs.mkdirSync(out, { recursive: true });
const tsv = [];
for (const [name, file, change, expect, absent] of mutants) {
  const dir = path.join(out, name);
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir);
  for (const f of files) {
    let text = texts[f];
    if (name === "roundtrip") text = dump(yaml.loadAll(text).filter((x) => x !== null));
    if (f === file) {
      if (typeof change === "function") {
        const docs = yaml.loadAll(text).filter((x) => x !== null);
        change(docs);
        text = dump(docs);
      } else {
        const [from, to] = change.text;
        if (!text.includes(from)) throw new Error(`mutants.js: ${name}: "${from}" not in ${f}`);
        text = text.replace(from, to);
      }
      if (text === texts[f]) throw new Error(`mutants.js: ${name}: ${f} did not change`);
    }
    fs.writeFileSync(path.join(dir, f), text);
  }
  tsv.push([name, expect, absent].join("\t"));
}
fs.writeFileSync(path.join(out, "mutants.tsv"), tsv.join("\n") + "\n");
console.log(`mutants.js: ${mutants.length} copies in ${out}`);
