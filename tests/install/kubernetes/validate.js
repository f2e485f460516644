#!/usr/bin/env node
// Offline check of Kubernetes manifests (deploy/kubernetes/*.yaml), no cluster needed:
//
//   node validate.js [--source-dir DIR] PATH...     PATH: a .yaml file or a directory of them
//
// Every YAML document of every file goes through these stages; each problem is printed as
// "file: Kind/name: [stage] path: message" and the exit status is 1 if there is any.
//
//   [yaml]    the file parses; no plain scalar that YAML 1.1 (what kubectl's parser speaks) reads
//             differently from YAML 1.2 (what js-yaml speaks): 0400, yes/no/on/off, 0o17, 1:30.
//             Otherwise this check would see another value than the cluster does.
//   [kind]    apiVersion + kind name a resource class of kubernetes-models (else: unknown)
//   [meta]    metadata.name is there and is a valid name; no kind/name twice
//   [schema]  the class's .validate(): ajv against the Kubernetes OpenAPI schema (types,
//             required fields, enums). It does not reject unknown fields, hence:
//   [fields]  every document is compiled as TypeScript, `const doc: I<Kind> = <the document as an
//             object literal>`, with kubernetes-models' interfaces: an object literal assigned to
//             a declared type may only name that type's properties, and this check applies to
//             every nested literal (pod template, containers, probes, ...), so a misspelt field
//             anywhere is an error. Also types and required fields, a second time.
//   [refs]    the documents agree with each other: selectors match the pod labels of a workload
//             in these files, a StatefulSet's serviceName is a headless Service selecting its
//             pods, Service targetPorts and probe ports are container ports, volume mounts name
//             volumes, referenced Secrets / ConfigMaps / PVCs (and their keys) are defined here,
//             $(VAR) in command/args names a declared env var, an Indexed Job finds a file for
//             each index in the ConfigMap volume its args point into, resource names in
//             requests/limits are resource names (a map: the [fields] check cannot see them).
//   [project] with --source-dir (sabodem's tree): sabodem containers use only flags the server
//             (server/app/server_main.cc) or the CLI (client/main.cc) declares; the server's --cores
//             equals its cpu request and limit; paths it writes are on writable volumes; the
//             --token-file is not a Secret volume file made group-readable by fsGroup (the
//             server refuses a token file with any group/other bit); case files in ConfigMaps are
//             a shipped case (cases/*.json) but for name, seed and numerics.threads, with
//             distinct seeds and threads within the container's cpu limit.
"use strict";

const fs = require("fs");
const path = require("path");
const yaml = require("js-yaml");
const ts = require("typescript");

// ---------------------------------------------------------------------------------- arguments
function usage(msg) {
  if (msg) console.error(`validate.js: ${msg}`);
  console.error("usage: node validate.js [--source-dir DIR] [--each] PATH...  (PATH: .yaml file or directory;\n" +
    "       --each: every PATH is checked as a set of its own, in one process)");
  process.exit(2);
}
let sourceDir = null;
let each = false;
const inputs = [];
for (let i = 2; i < process.argv.length; ++i) {
  const a = process.argv[i];
  if (a === "--source-dir") {
    if (++i >= process.argv.length) usage("--source-dir needs a directory");
    sourceDir = process.argv[i];
  } else if (a === "--each") {
    each = true;
  } else if (a === "-h" || a === "--help") {
    usage();
  } else if (a.startsWith("-")) {
    usage(`unknown option ${a}`);
  } else {
    inputs.push(a);
  }
}
if (inputs.length === 0) usage("no PATH given");

function yamlFiles(p) {
  let st;
  try {
    st = fs.statSync(p);
  } catch (e) {
    usage(`${p}: ${e.code || e.message}`);
  }
  if (!st.isDirectory()) return [p];
  const found = fs.readdirSync(p).sort().filter((f) => /\.ya?ml$/.test(f)).map((f) => path.join(p, f));
  if (found.length === 0) usage(`no .yaml files in ${p}`);
  return found;
}
const sets = each
  ? inputs.map((p) => ({ label: p, files: yamlFiles(p), problems: [], docs: [] }))
  : [{ label: inputs.join(" "), files: inputs.flatMap(yamlFiles), problems: [], docs: [] }];

// ------------------------------------------------------------------------------------ problems
let current = null; // the set being checked
function problem(doc, stage, where, msg) {
  const who = doc && doc.obj && typeof doc.obj === "object"
    ? `${doc.obj.kind || "?"}/${(doc.obj.metadata && doc.obj.metadata.name) || "?"}`
    : "?";
  const file = doc ? `${doc.file}${doc.count > 1 ? ` (document ${doc.index + 1})` : ""}` : "-";
  ((doc && doc.set) || current).problems.push(`${file}: ${who}: [${stage}] ${where ? where + ": " : ""}${msg}`);
}

// ----------------------------------------------------------------------------------- [yaml]
// Plain scalars that YAML 1.1 (sigs.k8s.io/yaml, go-yaml v2: kubectl and the API server) and
// YAML 1.2 core (js-yaml) resolve to different values.
const YAML11_AMBIGUOUS = new RegExp(
  "^(?:" +
    "y|Y|yes|Yes|YES|n|N|no|No|NO|on|On|ON|off|Off|OFF" + // 1.1 booleans, 1.2 strings
    "|[-+]?0[0-9_]+" + //                                   1.1 octal, 1.2 decimal
    "|[-+]?0o[0-7_]+" + //                                  1.2 octal, 1.1 string
    "|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\\.[0-9_]*)?" + // 1.1 base 60, 1.2 string
    ")$");
class Ambiguous {
  constructor(text) {
    this.text = text;
  }
}
const ambiguousType = new yaml.Type("tag:sabodem.invalid,2026:yaml11-ambiguous", {
  kind: "scalar",
  resolve: (s) => s !== null && YAML11_AMBIGUOUS.test(s),
  construct: (s) => new Ambiguous(s),
});
// js-yaml's core schema with the check in front (implicit types are tried in order), and no
// timestamps (the API server sees dates as strings)
const SCHEMA = yaml.FAILSAFE_SCHEMA.extend({
  implicit: [ambiguousType, yaml.types.null, yaml.types.bool, yaml.types.int, yaml.types.float,
    yaml.types.merge],
});

function replaceAmbiguous(v, where, found) {
  if (v instanceof Ambiguous) {
    found.push({ where, text: v.text });
    return v.text;
  }
  if (Array.isArray(v)) return v.map((x, i) => replaceAmbiguous(x, `${where}[${i}]`, found));
  if (v && typeof v === "object") {
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = replaceAmbiguous(x, where ? `${where}.${k}` : k, found);
    return o;
  }
  return v;
}

// ----------------------------------------------------------------------------------- [fields]
// The document as a TypeScript object literal, remembering where each key and array element
// starts, so that a compiler error maps back to a path in the document.
function emitLiteral(value) {
  let out = "";
  const spans = [];
  function emit(v, where, indent) {
    if (Array.isArray(v)) {
      if (v.length === 0) return void (out += "[]");
      out += "[\n";
      v.forEach((x, i) => {
        out += indent + "  ";
        spans.push({ start: out.length, where: `${where}[${i}]` });
        emit(x, `${where}[${i}]`, indent + "  ");
        out += i + 1 < v.length ? ",\n" : "\n";
      });
      out += indent + "]";
    } else if (v && typeof v === "object") {
      const keys = Object.keys(v);
      if (keys.length === 0) return void (out += "{}");
      out += "{\n";
      keys.forEach((k, i) => {
        out += indent + "  ";
        const w = where ? `${where}.${k}` : k;
        spans.push({ start: out.length, where: w });
        out += (/^[A-Za-z_$][A-Za-z0-9_$]*$/.test(k) ? k : JSON.stringify(k)) + ": ";
        emit(v[k], w, indent + "  ");
        out += i + 1 < keys.length ? ",\n" : "\n";
      });
      out += indent + "}";
    } else {
      out += v === undefined ? "undefined" : JSON.stringify(v);
    }
  }
  return { emit: (prefix) => { out = prefix; emit(value, "", ""); return out; }, spans };
}

function typeCheck(docsToCheck) {
  if (docsToCheck.length === 0) return;
  // The generated files are never written: the compiler host serves them from memory, at paths
  // next to the node_modules that holds kubernetes-models, so that its imports resolve.
  const pkgDir = path.dirname(require.resolve("kubernetes-models/package.json"));
  const root = path.resolve(pkgDir, "..", "..");
  const virtualDir = path.join(root, ".validate-generated");
  const virtual = new Map();
  docsToCheck.forEach((doc, n) => {
    const lit = emitLiteral(doc.obj);
    const head = `import type { ${doc.model.iface} } from ${JSON.stringify(doc.model.module)};\n` +
      `export const doc${n}: ${doc.model.iface} = `;
    const text = lit.emit(head) + ";\n";
    virtual.set(path.join(virtualDir, `doc${n}.ts`), { text, spans: lit.spans, doc });
  });
  const options = {
    strict: true,
    noEmit: true,
    skipLibCheck: true,
    types: [],
    lib: ["lib.es2020.d.ts"],
    target: ts.ScriptTarget.ES2020,
    module: ts.ModuleKind.CommonJS,
    moduleResolution: ts.ModuleResolutionKind.Node10,
  };
  const host = ts.createCompilerHost(options, true);
  const getSourceFile = host.getSourceFile.bind(host);
  const fileExists = host.fileExists.bind(host);
  const readFile = host.readFile.bind(host);
  host.getSourceFile = (f, lang, onError, create) =>
    virtual.has(path.resolve(f))
      ? ts.createSourceFile(f, virtual.get(path.resolve(f)).text, lang, true)
      : getSourceFile(f, lang, onError, create);
  host.fileExists = (f) => virtual.has(path.resolve(f)) || fileExists(f);
  host.readFile = (f) => (virtual.has(path.resolve(f)) ? virtual.get(path.resolve(f)).text : readFile(f));
  host.writeFile = () => {
    throw new Error("validate.js: the type check must not write files");
  };
  const program = ts.createProgram({ rootNames: [...virtual.keys()], options, host });
  for (const d of program.getOptionsDiagnostics().concat(program.getGlobalDiagnostics()))
    for (const set of sets) set.problems.push(`-: ?: [fields] TypeScript: ${ts.flattenDiagnosticMessageText(d.messageText, " ")}`);
  for (const [file, v] of virtual) {
    const sf = program.getSourceFile(file);
    const diags = program.getSyntacticDiagnostics(sf).concat(program.getSemanticDiagnostics(sf));
    for (const d of diags) {
      let where = "";
      for (const s of v.spans) if (s.start <= d.start) where = s.where; else break;
      const lines = ts.flattenDiagnosticMessageText(d.messageText, "\n").split("\n").map((l) => l.trim());
      // the chain runs from the whole document down to the field: its last line names the field
      let msg = lines[lines.length - 1];
      if (msg.length > 300) msg = msg.slice(0, 300) + " ...";
      problem(v.doc, "fields", where, msg);
    }
  }
}
// ------------------------------------------------------------------ one set of manifests
// every stage but [fields], which runs once for all sets (one TypeScript program)
function checkSet(set) {
  current = set;
  const docs = [];
  for (const file of set.files) {
    let loaded;
    try {
      loaded = yaml.loadAll(fs.readFileSync(file, "utf8"), null, { schema: SCHEMA, filename: file });
    } catch (e) {
      problem({ file, index: 0, count: 1 }, "yaml", "", e.message.split("\n")[0]);
      continue;
    }
    const nonEmpty = loaded.filter((d) => d !== null && d !== undefined);
    if (nonEmpty.length === 0)
      problem({ file, index: 0, count: 1 }, "yaml", "", "no documents in the file");
    nonEmpty.forEach((raw, index) => {
      const found = [];
      const obj = replaceAmbiguous(raw, "", found);
      const doc = { file: path.basename(file), path: file, index, count: nonEmpty.length, obj, set };
      for (const f of found)
        problem(doc, "yaml", f.where || "(document)",
          `plain scalar ${f.text} reads as another value in YAML 1.1 (kubectl) than in YAML 1.2: ` +
          "quote it, or write a number in decimal");
      if (!obj || typeof obj !== "object" || Array.isArray(obj)) {
        problem(doc, "yaml", "", "a document must be a mapping (a Kubernetes object)");
        return;
      }
      docs.push(doc);
    });
  }

  // ------------------------------------------------------------------------------- [kind] [meta]
  const GROUP_VERSION = /^(?:[a-z0-9]([-a-z0-9]*[a-z0-9])?(?:\.[a-z0-9]([-a-z0-9]*[a-z0-9])?)*\/)?v[0-9]+(?:(?:alpha|beta)[0-9]+)?$/;
  function modelFor(apiVersion, kind) {
    if (typeof apiVersion !== "string" || !GROUP_VERSION.test(apiVersion)) return null;
    if (typeof kind !== "string" || !/^[A-Z][A-Za-z0-9]*$/.test(kind)) return null;
    const mod = `kubernetes-models/${apiVersion}/${kind}`;
    let m;
    try {
      m = require(mod);
    } catch (e) {
      if (e.code === "MODULE_NOT_FOUND" || e.code === "ERR_PACKAGE_PATH_NOT_EXPORTED") return null;
      throw e;
    }
    const Class = m[kind];
    // only resource classes carry apiVersion and kind (not StatefulSetSpec, Container, ...)
    if (typeof Class !== "function" || Class.apiVersion !== apiVersion || Class.kind !== kind) return null;
    return { Class, module: mod, iface: `I${kind}` };
  }

  const DNS1123_SUBDOMAIN = /^[a-z0-9]([-a-z0-9]*[a-z0-9])?(\.[a-z0-9]([-a-z0-9]*[a-z0-9])?)*$/;
  const DNS1035_LABEL = /^[a-z]([-a-z0-9]*[a-z0-9])?$/;
  const seen = new Map();
  const valid = []; // documents that have a model
  for (const doc of docs) {
    const o = doc.obj;
    doc.model = modelFor(o.apiVersion, o.kind);
    if (!doc.model)
      problem(doc, "kind", "", `unknown apiVersion/kind ${JSON.stringify(o.apiVersion)} ${JSON.stringify(o.kind)} ` +
        "(no such resource in kubernetes-models)");
    const name = o.metadata && o.metadata.name;
    if (typeof name !== "string" || name === "") {
      problem(doc, "meta", "metadata.name", "missing (every object needs a name)");
    } else if (!(name.length <= 253 && DNS1123_SUBDOMAIN.test(name))) {
      problem(doc, "meta", "metadata.name", `${JSON.stringify(name)} is not a DNS-1123 subdomain`);
    } else if (o.kind === "Service" && !(name.length <= 63 && DNS1035_LABEL.test(name))) {
      problem(doc, "meta", "metadata.name", `${JSON.stringify(name)}: a Service name is a DNS-1035 label`);
    } else {
      const key = `${o.apiVersion}/${o.kind}/${name}`;
      if (seen.has(key)) problem(doc, "meta", "metadata.name", `${o.kind} ${name} is also defined in ${seen.get(key)}`);
      else seen.set(key, doc.file);
    }
    if (doc.model) valid.push(doc);
  }

  // ----------------------------------------------------------------------------------- [schema]
  for (const doc of valid) {
    try {
      new doc.model.Class(doc.obj).validate();
    } catch (e) {
      const errs = Array.isArray(e.errors) && e.errors.length ? e.errors : null;
      if (errs) {
        for (const er of errs)
          problem(doc, "schema", (er.instancePath || "").replace(/\/([0-9]+)(?=\/|$)/g, "[$1]").replace(/^\//, "").replace(/\//g, "."),
            er.message + (er.params && er.params.allowedValues ? `: ${er.params.allowedValues.join(", ")}` : ""));
      } else {
        problem(doc, "schema", "", e.message);
      }
    }
  }

  // ------------------------------------------------------------------------------------- [refs]
  const byKind = (kind) => valid.filter((d) => d.obj.kind === kind);
  const named = (kind, name) => byKind(kind).find((d) => d.obj.metadata && d.obj.metadata.name === name);
  const asArray = (v) => (Array.isArray(v) ? v : []);
  const isObj = (v) => v && typeof v === "object" && !Array.isArray(v);

  // workloads: documents with a pod template
  function podTemplateOf(o) {
    const s = o.spec || {};
    switch (o.kind) {
      case "Pod": return { metadata: o.metadata || {}, spec: s, where: "spec" };
      case "CronJob": {
        const t = ((s.jobTemplate || {}).spec || {}).template;
        return isObj(t) ? { metadata: t.metadata || {}, spec: t.spec || {}, where: "spec.jobTemplate.spec.template.spec" } : null;
      }
      case "StatefulSet": case "Deployment": case "DaemonSet": case "ReplicaSet": case "Job":
      case "ReplicationController":
        return isObj(s.template)
          ? { metadata: s.template.metadata || {}, spec: s.template.spec || {}, where: "spec.template.spec" } : null;
      default: return null;
    }
  }
  const workloads = [];
  for (const doc of valid) {
    const t = podTemplateOf(doc.obj);
    if (t) workloads.push({ doc, labels: isObj(t.metadata.labels) ? t.metadata.labels : {}, spec: t.spec, where: t.where });
  }

  function mapSelects(sel, labels) {
    return Object.entries(sel).every(([k, v]) => labels[k] === v);
  }
  function labelSelectorSelects(sel, labels) {
    if (!isObj(sel)) return false;
    if (isObj(sel.matchLabels) && !mapSelects(sel.matchLabels, labels)) return false;
    for (const e of asArray(sel.matchExpressions)) {
      const has = Object.prototype.hasOwnProperty.call(labels, e.key);
      const vals = asArray(e.values);
      if (e.operator === "In" && !(has && vals.includes(labels[e.key]))) return false;
      if (e.operator === "NotIn" && has && vals.includes(labels[e.key])) return false;
      if (e.operator === "Exists" && !has) return false;
      if (e.operator === "DoesNotExist" && has) return false;
    }
    return isObj(sel.matchLabels) && Object.keys(sel.matchLabels).length > 0 || asArray(sel.matchExpressions).length > 0;
  }
  const allContainers = (spec) => asArray(spec.initContainers).map((c, i) => ({ c, where: `initContainers[${i}]` }))
    .concat(asArray(spec.containers).map((c, i) => ({ c, where: `containers[${i}]` })));
  const portsOf = (spec) => asArray(spec.containers).flatMap((c) => asArray(c.ports));

  function dataKeys(o) {
    return new Set(Object.keys(isObj(o.data) ? o.data : {}).concat(Object.keys(isObj(o.stringData) ? o.stringData : {}))
      .concat(Object.keys(isObj(o.binaryData) ? o.binaryData : {})));
  }
  function checkObjectRef(doc, where, kind, name, keys, optional) {
    if (optional === true) return;
    const target = named(kind, name);
    if (!target) return problem(doc.doc || doc, "refs", where, `${kind} ${JSON.stringify(name)} is not defined in these files`);
    const have = dataKeys(target.obj);
    for (const k of keys || []) if (!have.has(k))
      problem(doc.doc || doc, "refs", where, `${kind} ${name} has no key ${JSON.stringify(k)}`);
  }

  // workload selectors and StatefulSet governing Services
  for (const w of workloads) {
    const o = w.doc.obj;
    const s = o.spec || {};
    if (["StatefulSet", "Deployment", "DaemonSet", "ReplicaSet"].includes(o.kind) || (o.kind === "Job" && s.manualSelector)) {
      if (isObj(s.selector) && !labelSelectorSelects(s.selector, w.labels))
        problem(w.doc, "refs", "spec.selector", "does not select the pod template's labels");
    }
    if (o.kind === "StatefulSet") {
      if (typeof s.serviceName !== "string" || s.serviceName === "") {
        problem(w.doc, "refs", "spec.serviceName", "missing: name the headless Service that gives the pods stable DNS names");
      } else {
        const svc = named("Service", s.serviceName);
        if (!svc) problem(w.doc, "refs", "spec.serviceName", `Service ${s.serviceName} is not defined in these files`);
        else {
          const ss = svc.obj.spec || {};
          if (ss.clusterIP !== "None") problem(w.doc, "refs", "spec.serviceName", `Service ${s.serviceName} is not headless (clusterIP: None)`);
          if (!isObj(ss.selector) || !mapSelects(ss.selector, w.labels))
            problem(w.doc, "refs", "spec.serviceName", `Service ${s.serviceName} does not select this StatefulSet's pods`);
        }
      }
    }
  }

  // Services: select pods of some workload here, and their target ports exist on every one
  for (const doc of byKind("Service")) {
    const s = doc.obj.spec || {};
    if (s.type === "ExternalName") continue;
    if (!isObj(s.selector) || Object.keys(s.selector).length === 0) {
      problem(doc, "refs", "spec.selector", "missing: a Service here must select the pods of a workload in these files");
      continue;
    }
    const selected = workloads.filter((w) => mapSelects(s.selector, w.labels));
    if (selected.length === 0) {
      problem(doc, "refs", "spec.selector", `${JSON.stringify(s.selector)} selects no pods of any workload in these files`);
      continue;
    }
    asArray(s.ports).forEach((p, i) => {
      const target = p.targetPort === undefined ? p.port : p.targetPort;
      for (const w of selected) {
        const ports = portsOf(w.spec);
        const ok = typeof target === "string" ? ports.some((cp) => cp.name === target)
          : ports.some((cp) => cp.containerPort === target);
        if (!ok) problem(doc, "refs", `spec.ports[${i}].targetPort`,
          `${JSON.stringify(target)} is not a container port of ${w.doc.obj.kind}/${w.doc.obj.metadata.name}`);
      }
    });
  }

  // Pod specs: ports, probes, mounts, volumes' references, env references, $(VAR)
  const IANA_SVC_NAME = /^(?=.*[a-z])(?!.*--)[a-z0-9]([-a-z0-9]*[a-z0-9])?$/;
  const INDEX_ANNOTATION = "metadata.annotations['batch.kubernetes.io/job-completion-index']";
  for (const w of workloads) {
    const spec = w.spec;
    const o = w.doc.obj;
    const volumes = new Map(asArray(spec.volumes).map((v) => [v.name, v]));
    const claimTemplates = o.kind === "StatefulSet"
      ? new Set(asArray((o.spec || {}).volumeClaimTemplates).map((t) => t.metadata && t.metadata.name)) : new Set();
    const portNames = new Set();
    for (const { c, where } of allContainers(spec)) {
      const cw = `${w.where}.${where}`;
      asArray(c.ports).forEach((p, i) => {
        if (p.name === undefined) return;
        if (!(typeof p.name === "string" && p.name.length <= 15 && IANA_SVC_NAME.test(p.name)))
          problem(w.doc, "refs", `${cw}.ports[${i}].name`, `${JSON.stringify(p.name)} is not a valid port name (IANA_SVC_NAME, at most 15 characters)`);
        if (portNames.has(p.name)) problem(w.doc, "refs", `${cw}.ports[${i}].name`, `port name ${p.name} used twice in the pod`);
        portNames.add(p.name);
      });
      for (const probeKind of ["startupProbe", "readinessProbe", "livenessProbe"]) {
        const pr = c[probeKind];
        if (!isObj(pr)) continue;
        const ports = asArray(c.ports);
        const checkPort = (port, sub, byNameOk) => {
          const ok = typeof port === "string" ? byNameOk && ports.some((cp) => cp.name === port)
            : ports.some((cp) => cp.containerPort === port);
          if (!ok) problem(w.doc, "refs", `${cw}.${probeKind}.${sub}.port`, typeof port === "string" && !byNameOk
            ? `${JSON.stringify(port)}: a gRPC probe takes a port number, not a name`
            : `${JSON.stringify(port)} is not a port of container ${c.name}`);
        };
        if (isObj(pr.grpc)) checkPort(pr.grpc.port, "grpc", false);
        if (isObj(pr.httpGet)) checkPort(pr.httpGet.port, "httpGet", true);
        if (isObj(pr.tcpSocket)) checkPort(pr.tcpSocket.port, "tcpSocket", true);
      }
      asArray(c.volumeMounts).forEach((m, i) => {
        if (!volumes.has(m.name) && !claimTemplates.has(m.name))
          problem(w.doc, "refs", `${cw}.volumeMounts[${i}].name`, `${JSON.stringify(m.name)} names no volume of the pod${o.kind === "StatefulSet" ? " nor a volumeClaimTemplate" : ""}`);
      });
      // resources.requests/limits are maps (no field check can see a misspelt key in them)
    for (const kind of ["requests", "limits"]) {
      const r = (c.resources || {})[kind];
      if (!isObj(r)) continue;
      for (const k of Object.keys(r))
        if (!/^(cpu|memory|ephemeral-storage|hugepages-[0-9]+[KMGTPE]i?)$/.test(k) && !k.includes("/"))
          problem(w.doc, "refs", `${cw}.resources.${kind}.${k}`, "not a resource name (cpu, memory, ephemeral-storage, hugepages-<size>, or <domain>/<name>)");
    }
    const env = new Map(asArray(c.env).map((e) => [e.name, e]));
      asArray(c.env).forEach((e, i) => {
        const vf = e.valueFrom || {};
        if (isObj(vf.secretKeyRef)) checkObjectRef(w, `${cw}.env[${i}]`, "Secret", vf.secretKeyRef.name, [vf.secretKeyRef.key], vf.secretKeyRef.optional);
        if (isObj(vf.configMapKeyRef)) checkObjectRef(w, `${cw}.env[${i}]`, "ConfigMap", vf.configMapKeyRef.name, [vf.configMapKeyRef.key], vf.configMapKeyRef.optional);
      });
      asArray(c.envFrom).forEach((e, i) => {
        if (isObj(e.secretRef)) checkObjectRef(w, `${cw}.envFrom[${i}]`, "Secret", e.secretRef.name, [], e.secretRef.optional);
        if (isObj(e.configMapRef)) checkObjectRef(w, `${cw}.envFrom[${i}]`, "ConfigMap", e.configMapRef.name, [], e.configMapRef.optional);
      });
      // $(VAR) is expanded by the kubelet from the container's env; an unknown one stays literal
      const argv = asArray(c.command).concat(asArray(c.args));
      for (const a of argv) {
        if (typeof a !== "string") continue;
        for (const m of a.replace(/\$\$/g, "").matchAll(/\$\(([A-Za-z_][A-Za-z0-9_]*)\)/g))
          if (!env.has(m[1]) && asArray(c.envFrom).length === 0)
            problem(w.doc, "refs", `${cw}`, `$(${m[1]}) in command/args names no env var of the container: it would stay literal`);
      }
      // an Indexed Job reading a file per index from a ConfigMap volume
      const js = o.spec || {};
      if (o.kind === "Job" && js.completionMode === "Indexed" && Number.isInteger(js.completions)) {
        const indexVars = [...env.values()].filter((e) => e.valueFrom && e.valueFrom.fieldRef && e.valueFrom.fieldRef.fieldPath === INDEX_ANNOTATION).map((e) => e.name);
        for (const a of argv) {
          if (typeof a !== "string") continue;
          const v = indexVars.find((n) => a.includes(`$(${n})`));
          if (!v) continue;
          for (const m of asArray(c.volumeMounts)) {
            const vol = volumes.get(m.name);
            if (!vol || !isObj(vol.configMap) || !a.startsWith(m.mountPath.replace(/\/$/, "") + "/")) continue;
            const cm = named("ConfigMap", vol.configMap.name);
            if (!cm) continue; // reported with the volumes
            const files = asArray(vol.configMap.items).length
              ? new Map(vol.configMap.items.map((it) => [it.path, it.key]))
              : new Map([...dataKeys(cm.obj)].map((k) => [k, k]));
            for (let idx = 0; idx < js.completions; ++idx) {
              const rel = a.replace(m.mountPath.replace(/\/$/, "") + "/", "").split(`$(${v})`).join(String(idx));
              if (!files.has(rel))
                problem(w.doc, "refs", `${cw}`, `index ${idx} reads ${m.mountPath.replace(/\/$/, "")}/${rel}, but ConfigMap ${cm.obj.metadata.name} has no such file`);
            }
          }
        }
      }
    }
    asArray(spec.volumes).forEach((v, i) => {
      const vw = `${w.where}.volumes[${i}]`;
      const itemKeys = (src) => asArray(src.items).map((it) => it.key);
      if (isObj(v.secret)) checkObjectRef(w, vw, "Secret", v.secret.secretName, itemKeys(v.secret), v.secret.optional);
      if (isObj(v.configMap)) checkObjectRef(w, vw, "ConfigMap", v.configMap.name, itemKeys(v.configMap), v.configMap.optional);
      if (isObj(v.persistentVolumeClaim) && !named("PersistentVolumeClaim", v.persistentVolumeClaim.claimName))
        problem(w.doc, "refs", vw, `PersistentVolumeClaim ${JSON.stringify(v.persistentVolumeClaim.claimName)} is not defined in these files`);
      if (isObj(v.projected)) for (const src of asArray(v.projected.sources)) {
        if (isObj(src.secret)) checkObjectRef(w, vw, "Secret", src.secret.name, itemKeys(src.secret), src.secret.optional);
        if (isObj(src.configMap)) checkObjectRef(w, vw, "ConfigMap", src.configMap.name, itemKeys(src.configMap), src.configMap.optional);
      }
    });
  }

  // ---------------------------------------------------------------------------------- [project]
  function declaredFlags(file) {
    const text = fs.readFileSync(file, "utf8");
    const flags = new Set(["--help", "-h"]);
    for (const m of text.matchAll(/(?:add_option|add_flag|set_version_flag)\(\s*"([^"]+)"/g))
      for (const n of m[1].split(",")) flags.add(n.trim());
    return flags;
  }
  function cpuOf(q) {
    if (typeof q === "number") return q;
    if (typeof q !== "string") return NaN;
    const m = /^([0-9.]+)(m?)$/.exec(q);
    return m ? Number(m[1]) / (m[2] ? 1000 : 1) : NaN;
  }
  function flagValue(argv, flag) {
    for (let i = 0; i < argv.length; ++i) {
      if (argv[i] === flag) return argv[i + 1];
      if (typeof argv[i] === "string" && argv[i].startsWith(flag + "=")) return argv[i].slice(flag.length + 1);
    }
    return undefined;
  }
  function mountFor(c, file) {
    let best = null;
    for (const m of asArray(c.volumeMounts)) {
      const mp = m.mountPath.replace(/\/$/, "");
      if ((file === mp || file.startsWith(mp + "/")) && (!best || mp.length > best.mountPath.replace(/\/$/, "").length)) best = m;
    }
    return best;
  }
  const stripJson = (c) => {
    const x = JSON.parse(JSON.stringify(c));
    delete x.name;
    delete x.seed;
    if (isObj(x.numerics)) {
      delete x.numerics.threads;
      if (Object.keys(x.numerics).length === 0) delete x.numerics;
    }
    return x;
  };
  function canonical(v) {
    if (Array.isArray(v)) return v.map(canonical);
    if (isObj(v)) return Object.fromEntries(Object.keys(v).sort().map((k) => [k, canonical(v[k])]));
    return v;
  }

  if (sourceDir) {
    const serverFlags = declaredFlags(path.join(sourceDir, "server", "app", "server_main.cc"));
    const cliFlags = declaredFlags(path.join(sourceDir, "client", "main.cc"));
    const shipped = fs.readdirSync(path.join(sourceDir, "cases")).filter((f) => f.endsWith(".json"))
      .map((f) => ({ f, c: JSON.stringify(canonical(stripJson(JSON.parse(fs.readFileSync(path.join(sourceDir, "cases", f), "utf8"))))) }));

    for (const w of workloads) {
      const spec = w.spec;
      const podSc = spec.securityContext || {};
      const volumes = new Map(asArray(spec.volumes).map((v) => [v.name, v]));
      for (const { c, where } of allContainers(spec)) {
        const cw = `${w.where}.${where}`;
        if (typeof c.image !== "string" || !/(^|\/)sabodem(:|@|$)/.test(c.image)) continue;
        const cmd = asArray(c.command);
        const binary = cmd.length === 0 ? "sabodem-server" : path.basename(String(cmd[0]));
        if (binary !== "sabodem-server" && binary !== "sabodem") continue; // e.g. the token copy
        const argv = asArray(c.args).map(String);
        const flags = binary === "sabodem" ? cliFlags : serverFlags;
        for (const a of argv) {
          if (!/^--?[A-Za-z]/.test(a)) continue;
          const f = a.split("=")[0];
          if (!flags.has(f))
            problem(w.doc, "project", `${cw}.args`, `${f} is not a flag of ${binary} (${binary === "sabodem" ? "client/main.cc" : "server/app/server_main.cc"})`);
        }
        const res = c.resources || {};
        const req = cpuOf((res.requests || {}).cpu);
        const lim = cpuOf((res.limits || {}).cpu);
        if (binary === "sabodem-server") {
          const cores = Number(flagValue(argv, "--cores"));
          const workers = Number(flagValue(argv, "--workers") || 1);
          if (!(cores > 0)) problem(w.doc, "project", `${cw}.args`, "give --cores (0 means the node's cores, not the pod's cpu)");
          else {
            if (cores !== req || cores !== lim)
              problem(w.doc, "project", `${cw}.resources`, `cpu request ${req} and limit ${lim} must both equal --cores ${cores} (the job threads)`);
            if (!(workers >= 1) || cores % workers !== 0)
              problem(w.doc, "project", `${cw}.args`, `--cores ${cores} is not a multiple of --workers ${workers}: each job runs on cores / workers threads`);
          }
        }
        // paths the process writes must be on writable volumes; the files it reads on volumes
        const ro = (c.securityContext || {}).readOnlyRootFilesystem === true;
        for (const flag of ["--data-dir", "--out"]) {
          const p = flagValue(argv, flag);
          if (p === undefined) continue;
          const m = mountFor(c, p);
          if (ro && !m) problem(w.doc, "project", `${cw}.args`, `${flag} ${p} is on the read-only root filesystem`);
          else if (m && m.readOnly) problem(w.doc, "project", `${cw}.args`, `${flag} ${p} is on a read-only mount`);
        }
        for (const flag of ["--token-file", "--tls-cert", "--tls-key", "--tls-ca"]) {
          const p = flagValue(argv, flag);
          if (p === undefined) continue;
          const m = mountFor(c, p);
          if (!m) { problem(w.doc, "project", `${cw}.args`, `${flag} ${p} is on no volume`); continue; }
          if (flag !== "--token-file") continue;
          const v = volumes.get(m.name) || {};
          const atomic = v.secret || v.configMap || v.projected || v.downwardAPI;
          if (atomic && podSc.fsGroup !== undefined) {
            problem(w.doc, "project", `${cw}.args`, `--token-file ${p} is a file of volume ${m.name}, which with fsGroup the kubelet makes ` +
              "group-readable (0440, whatever defaultMode says); the server refuses a token file with any group/other bit: copy it (mode 0600) in an init container");
          } else if (atomic) {
            const mode = atomic.defaultMode === undefined ? 0o644 : atomic.defaultMode;
            if (mode & 0o077) problem(w.doc, "project", `${cw}.args`, `--token-file ${p}: volume ${m.name} has mode 0${mode.toString(8)}; the server refuses a token file with any group/other bit`);
          } else if (v.emptyDir) {
            const filled = asArray(spec.initContainers).some((ic) => asArray(ic.volumeMounts).some((im) => im.name === m.name && !im.readOnly));
            if (!filled) problem(w.doc, "project", `${cw}.args`, `--token-file ${p} is on emptyDir ${m.name}, which no init container writes`);
          }
        }
        // case files the container reads from ConfigMaps
        for (const m of asArray(c.volumeMounts)) {
          const v = volumes.get(m.name);
          if (!v || !isObj(v.configMap)) continue;
          const cm = named("ConfigMap", v.configMap.name);
          if (!cm || !isObj(cm.obj.data)) continue;
          const seeds = new Map();
          for (const [k, text] of Object.entries(cm.obj.data)) {
            if (!k.endsWith(".json")) continue;
            let cs;
            try {
              cs = JSON.parse(text);
            } catch (e) {
              problem(cm, "project", `data.${k}`, `not JSON: ${e.message}`);
              continue;
            }
            if (!isObj(cs) || !("seed" in cs) || !("boulders" in cs)) continue;
            const key = JSON.stringify(canonical(stripJson(cs)));
            if (!shipped.some((s) => s.c === key))
              problem(cm, "project", `data.${k}`, "is no shipped case (cases/*.json) but for name, seed and numerics.threads");
            if (seeds.has(cs.seed)) problem(cm, "project", `data.${k}`, `seed ${cs.seed} is also ${seeds.get(cs.seed)}'s`);
            seeds.set(cs.seed, k);
            const threads = (cs.numerics || {}).threads;
            if (!(Number.isInteger(threads) && threads > 0))
              problem(cm, "project", `data.${k}`, "give numerics.threads (0 or none: every core the process may run on, the node's, not the pod's cpu)");
            else if (!(threads <= lim) && binary === "sabodem")
              problem(cm, "project", `data.${k}`, `numerics.threads ${threads} is more than the cpu limit ${lim} of ${w.doc.obj.kind}/${w.doc.obj.metadata.name}`);
          }
        }
      }
    }
  }

  set.docs = docs;
  return valid;
}

// ---------------------------------------------------------------------------------- the result
const toTypeCheck = [];
for (const set of sets) toTypeCheck.push(...checkSet(set));
typeCheck(toTypeCheck);
let bad = 0;
for (const set of sets) {
  const n = set.problems.length;
  if (each) console.log(`=== ${set.label}`);
  for (const p of set.problems) console.log(p);
  if (n) {
    ++bad;
    console.log(`${each ? `--- ${set.label}: ` : "validate.js: "}${n} problem${n === 1 ? "" : "s"} in ${set.files.length} files`);
  } else {
    console.log(`${each ? `--- ${set.label}: ` : "validate.js: "}ok: ${set.docs.length} documents in ${set.files.length} files ` +
      `(${set.docs.map((d) => d.obj.kind).join(", ")})` + (sourceDir ? "" : "; no --source-dir: project checks skipped"));
  }
}
process.exit(bad ? 1 : 0);
